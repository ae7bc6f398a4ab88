// The whole study as one package (docs/data.md, "The study package"): every CSV of the exports, every stored
// version of the study definition, datapackage.json (Frictionless), dataset_description.json (schema.org Dataset,
// as Psych-DS asks), run.json (tava version, commit, time of export) and a README — as files (`tava export`) or
// one zip (`GET /api/admin/export/package.zip`).
#pragma once

#include <cstddef>
#include <ctime>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace tava::store {
class TrialStore;
}

namespace tava::server {

struct PackageFile {
  std::string path;  // relative, '/'-separated
  std::string content;
};

struct PackageOptions {
  bool pilot = false;     // the pilot participants instead of the real ones (as every export's ?pilot=1)
  bool excluded = false;  // keep the excluded participants' rows in missions, trials and questionnaires
  bool loadtest = false;  // with the load-test participants (?include=loadtest)
};

// The files as one zip archive (deflated; every entry's time `mtime`, so one package gives the same bytes),
// written to a temporary file ($TMPDIR, else /tmp; unlinked before this returns, so nothing is left behind
// even on a crash later) and read back by the returned producer (Response::stream) in pieces of kZipPiece
// bytes: GET /api/admin/export/package.zip never holds the archive in memory, only the files it is made of.
inline constexpr std::size_t kZipPiece = 64 * 1024;
std::function<bool(std::string& out)> zip_stream(const std::vector<PackageFile>& files, std::time_t mtime);

// The one package build a server process runs at a time (Admin::package and zip_stream; the sending after it
// is not held): owns_lock() is false while another build holds it, and the route answers 503 with Retry-After
// (kPackageRetryAfterS) rather than queueing builds, each of which holds the study's CSVs in memory.
using PackageBuild = std::unique_lock<std::mutex>;
PackageBuild try_package_build();
inline constexpr int kPackageRetryAfterS = 5;

// The package of study `name` from its database alone, without a Service (which registers the study): what
// `tava export` runs over a store opened with store::Access::read_only. Throws InvalidInput when the database
// has no such study.
std::vector<PackageFile> stored_study_package(store::TrialStore& store, const std::string& name,
                                              const PackageOptions& options);

// The commit tava was configured from ("unknown" outside a git checkout).
const char* build_commit();

}  // namespace tava::server

// The whole study as one package (docs/data.md, "The study package"): every CSV of the exports, every stored
// version of the study definition, datapackage.json (Frictionless), dataset_description.json (schema.org Dataset,
// as Psych-DS asks), run.json (tava version, commit, time of export) and a README — as files (`tava export`) or
// one zip (`GET /api/admin/export/package.zip`).
#pragma once

#include <ctime>
#include <string>
#include <vector>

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

// The files as one zip archive (deflated; every entry's time `mtime`, so one package gives the same bytes).
std::string zip_archive(const std::vector<PackageFile>& files, std::time_t mtime);

// The commit tava was configured from ("unknown" outside a git checkout).
const char* build_commit();

}  // namespace tava::server

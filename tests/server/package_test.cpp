// The study package's delivery (package.hpp): GET /api/admin/export/package.zip streamed from a temporary file
// that is gone once built, one build at a time (503 with Retry-After over real loopback bytes), and the package
// from a read-only database without a Service (`tava export`).
#include "tava/server/package.hpp"

#include <gtest/gtest.h>
#include <zip.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "harness.hpp"
#include "tava/store/open_store.hpp"

namespace {

using namespace harness;

// The entries of a zip held in memory: path → content.
std::map<std::string, std::string> unzip(const std::string& bytes) {
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* src = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
  EXPECT_NE(src, nullptr);
  zip_t* archive = zip_open_from_source(src, ZIP_RDONLY, &error);
  EXPECT_NE(archive, nullptr) << zip_error_strerror(&error);
  std::map<std::string, std::string> out;
  if (!archive) {
    zip_source_free(src);
    return out;
  }
  for (zip_int64_t i = 0; i < zip_get_num_entries(archive, 0); ++i) {
    zip_stat_t st;
    zip_stat_index(archive, static_cast<zip_uint64_t>(i), 0, &st);
    std::string content(st.size, '\0');
    zip_file_t* f = zip_fopen_index(archive, static_cast<zip_uint64_t>(i), 0);
    EXPECT_EQ(zip_fread(f, content.data(), st.size), static_cast<zip_int64_t>(st.size));
    zip_fclose(f);
    out[st.name] = content;
  }
  zip_close(archive);
  return out;
}

// A producer drained as the HTTP server drains it: the pieces, each at most kZipPiece bytes.
std::vector<std::string> drain(const std::function<bool(std::string&)>& producer) {
  std::vector<std::string> pieces;
  for (bool more = true; more;) {
    std::string piece;
    more = producer(piece);
    EXPECT_LE(piece.size(), tava::server::kZipPiece);
    pieces.push_back(piece);
  }
  return pieces;
}

// A package larger than one piece (1 MB of incompressible bytes): built in $TMPDIR, which is empty again as soon
// as zip_stream returns, and read back in pieces that make the archive of the files.
TEST(PackageStream, BigArchiveInPiecesFromAFileThatIsGone) {
  tava::test::TempDir tmp("tava-package");
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  ::setenv("TMPDIR", tmp.path().c_str(), 1);
  std::mt19937 rng(7);
  std::string noise(1 << 20, '\0');
  for (char& c : noise) c = static_cast<char>(rng() & 0xff);
  const std::vector<tava::server::PackageFile> files = {{"missions.csv", "a,b\n1,2\n"}, {"noise.bin", noise}};
  const auto producer = tava::server::zip_stream(files, 1700000000);
  EXPECT_TRUE(std::filesystem::is_empty(tmp.path())) << "the temporary archive is still in " << tmp.path();
  if (old)
    ::setenv("TMPDIR", saved.c_str(), 1);
  else
    ::unsetenv("TMPDIR");
  const auto pieces = drain(producer);
  EXPECT_GT(pieces.size(), 16u);  // > 1 MB in 64 KiB pieces
  std::string bytes;
  for (const auto& p : pieces) bytes += p;
  const auto entries = unzip(bytes);
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries.at("missions.csv"), "a,b\n1,2\n");
  EXPECT_EQ(entries.at("noise.bin"), noise);
}

class Package : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !std::getenv("TAVA_TEST_POSTGRES_URL"))
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
  }
};

// Over loopback: the zip (chunked) holds the server's exports; during another build a request gets 503 with
// Retry-After and the build slot back; no admin token is 401 even while a build runs.
TEST_P(Package, ZipOverLoopbackOneBuildAtATime) {
  TempDir dir(GetParam());
  Server s(dir);
  pass_intro(s, enroll_token(s));
  const std::string request = "GET /api/admin/export/package.zip HTTP/1.1\r\nHost: x\r\nConnection: close\r\n";
  {
    const tava::server::PackageBuild other = tava::server::try_package_build();
    ASSERT_TRUE(other.owns_lock());
    const std::string busy = raw_http(s.http->port(), request + "Authorization: Bearer " + kAdmin + "\r\n\r\n");
    EXPECT_EQ(raw_status(busy), 503) << busy;
    EXPECT_NE(busy.find("\r\nRetry-After: 5\r\n"), std::string::npos) << busy;
    EXPECT_NE(busy.find("another study package is being built"), std::string::npos) << busy;
    EXPECT_EQ(raw_status(raw_http(s.http->port(), request + "\r\n")), 401);
  }
  const std::string ok = raw_http(s.http->port(), request + "Authorization: Bearer " + kAdmin + "\r\n\r\n");
  ASSERT_EQ(raw_status(ok), 200) << ok.substr(0, 300);
  EXPECT_NE(ok.find("\r\nTransfer-Encoding: chunked\r\n"), std::string::npos);
  EXPECT_TRUE(tava::server::try_package_build().owns_lock()) << "the build slot is held after the build";
  const Reply zip = s.get("/api/admin/export/package.zip", kAdmin);
  ASSERT_EQ(zip.status, 200);
  EXPECT_EQ(zip.content_type, "application/zip");
  const auto entries = unzip(zip.text);
  for (const char* f : {"missions.csv", "trials.csv", "questionnaires.csv", "participants.csv", "events.csv"})
    EXPECT_EQ(entries.at(f), s.csv(f)) << f;
  EXPECT_TRUE(entries.count("study.toml") && entries.count("datapackage.json") && entries.count("run.json"));
  EXPECT_NE(entries.at("participants.csv").find("p00001"), std::string::npos);
}

// `tava export`'s path: the package from the database opened read-only, the same CSVs as the server's exports.
TEST_P(Package, FromAReadOnlyStoreWithoutAService) {
  TempDir dir(GetParam());
  std::map<std::string, std::string> exported;
  {
    Server s(dir);
    pass_intro(s, enroll_token(s));
    for (const char* f : {"missions.csv", "trials.csv", "questionnaires.csv", "participants.csv", "events.csv"})
      exported[f] = s.csv(f);
  }
  const auto store = tava::store::open_store(dir.db(), tava::store::Access::read_only);
  const auto files = tava::server::stored_study_package(*store, "test-study", {});
  std::map<std::string, std::string> got;
  for (const auto& f : files) got[f.path] = f.content;
  for (const auto& [file, content] : exported) EXPECT_EQ(got.at(file), content) << file;
  EXPECT_EQ(got.at("study.toml"), store->study_versions("test-study").back().definition);
  try {
    tava::server::stored_study_package(*store, "no-such-study", {});
    ADD_FAILURE() << "no error for an unknown study";
  } catch (const tava::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("study 'no-such-study': not in this database"), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, Package, ::testing::Values(Backend::sqlite, Backend::postgres),
                         [](const auto& p) { return std::string(tava::test::backend_name(p.param)); });

}  // namespace

#include "tava/server/package.hpp"

#include <unistd.h>
#include <zip.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>

#ifndef TAVA_COMMIT
#define TAVA_COMMIT "unknown"
#endif

namespace tava::server {

const char* build_commit() {
  return TAVA_COMMIT;
}

namespace {

[[noreturn]] void zip_failed(const char* what, zip_error_t* error) {
  const std::string message = std::string("zip: ") + what + ": " + zip_error_strerror(error);
  zip_error_fini(error);
  throw std::runtime_error(message);
}

}  // namespace

PackageBuild try_package_build() {
  static std::mutex building;
  return PackageBuild(building, std::try_to_lock);
}

std::function<bool(std::string& out)> zip_stream(const std::vector<PackageFile>& files, std::time_t mtime) {
  const char* tmpdir = std::getenv("TMPDIR");
  std::string path = std::string(tmpdir && *tmpdir ? tmpdir : "/tmp") + "/tava-package-XXXXXX";
  const int fd = ::mkstemp(path.data());
  if (fd < 0) throw std::runtime_error("zip: cannot create a temporary file in " + path + ": " + std::strerror(errno));
  ::close(fd);
  // The file goes on every path out: unlinked once open for reading (it lives while the producer does).
  struct Unlink {
    std::string path;
    ~Unlink() { ::unlink(path.c_str()); }
  } unlink_at_exit{path};

  int code = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_TRUNCATE, &code);
  if (!archive) {
    zip_error_t error;
    zip_error_init_with_code(&error, code);
    zip_failed("open", &error);
  }
  const auto fail = [&](const char* what) {
    const std::string message = std::string("zip: ") + what + ": " + zip_error_strerror(zip_get_error(archive));
    zip_discard(archive);
    throw std::runtime_error(message);
  };
  for (const auto& f : files) {
    zip_source_t* data = zip_source_buffer(archive, f.content.data(), f.content.size(), 0);
    if (!data) fail("source");
    const zip_int64_t index = zip_file_add(archive, f.path.c_str(), data, ZIP_FL_ENC_UTF_8);
    if (index < 0) {
      zip_source_free(data);
      fail("add");
    }
    if (zip_file_set_mtime(archive, static_cast<zip_uint64_t>(index), mtime, 0) < 0) fail("mtime");
  }
  if (zip_close(archive) < 0) fail("close");  // writes the archive (libzip: a temporary file renamed onto path)

  std::shared_ptr<std::FILE> in(std::fopen(path.c_str(), "rb"), [](std::FILE* f) {
    if (f) std::fclose(f);
  });
  if (!in) throw std::runtime_error("zip: cannot read the archive back from " + path);
  return [in](std::string& out) {
    out.resize(kZipPiece);
    const std::size_t n = std::fread(out.data(), 1, kZipPiece, in.get());
    out.resize(n);
    if (std::ferror(in.get())) throw std::runtime_error("zip: read error on the temporary archive");
    return n == kZipPiece;
  };
}

}  // namespace tava::server

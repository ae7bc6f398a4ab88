#include "tava/server/package.hpp"

#include <zip.h>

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

std::string zip_archive(const std::vector<PackageFile>& files, std::time_t mtime) {
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* buffer = zip_source_buffer_create(nullptr, 0, 0, &error);
  if (!buffer) zip_failed("buffer", &error);
  zip_t* archive = zip_open_from_source(buffer, ZIP_TRUNCATE, &error);
  if (!archive) {
    zip_source_free(buffer);
    zip_failed("open", &error);
  }
  zip_source_keep(buffer);  // kept past zip_close: it then holds the archive
  const auto fail = [&](const char* what) {
    zip_error_t* e = zip_get_error(archive);
    const std::string message = std::string("zip: ") + what + ": " + zip_error_strerror(e);
    zip_discard(archive);
    zip_source_free(buffer);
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
  if (zip_close(archive) < 0) fail("close");
  std::string out;
  zip_stat_t st;
  if (zip_source_stat(buffer, &st) < 0 || zip_source_open(buffer) < 0) {
    zip_source_free(buffer);
    throw std::runtime_error("zip: cannot read the archive back");
  }
  out.resize(st.size);
  const zip_int64_t n = zip_source_read(buffer, out.data(), st.size);
  zip_source_close(buffer);
  zip_source_free(buffer);
  if (n < 0 || static_cast<zip_uint64_t>(n) != st.size) throw std::runtime_error("zip: short read of the archive");
  return out;
}

}  // namespace tava::server

// Writing output files: every file tava writes (CSVs, reports, study and run descriptions, priors) appears
// whole or not at all. Any failure is a tava::IoError (exit code 74, ExitCode::io) naming the path; a failed
// write never counts as bad input.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace tava::study {

// A file written through a temporary file in the same folder (`<name>.partial-<pid>-<n>`): write() appends
// (buffered), commit() flushes, fsyncs, renames it over `path` and fsyncs the folder. Destroyed without commit() (an
// exception on the way), the temporary file is removed and `path` is left as it was.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(std::string_view text);
  void commit();
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  void flush();
  std::filesystem::path path_, partial_;
  std::string buffer_;
  int fd_ = -1;
};

// Writes `text` to `path` atomically (an AtomicFile written and committed at once).
void write_file_atomic(const std::filesystem::path& path, std::string_view text);

// Creates a folder and its parents (nothing when it exists); IoError when it cannot.
void create_folder(const std::filesystem::path& dir);

}  // namespace tava::study

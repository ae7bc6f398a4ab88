// A fresh, empty folder under the system's temporary directory for one test, removed with everything in it at
// the end of the scope. The one temporary folder of the tests (TempDb, the server harness's folder and the
// SQLite file of test_database.hpp live in one).
#pragma once

#include <filesystem>
#include <random>
#include <string>
#include <system_error>

namespace tava::test {

class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "tava-test") {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  // A path in the folder (not created).
  [[nodiscard]] std::filesystem::path operator/(const std::filesystem::path& name) const { return path_ / name; }
  // Number of entries in the folder (files and folders, not recursive).
  [[nodiscard]] std::size_t entries() const {
    return static_cast<std::size_t>(
        std::distance(std::filesystem::directory_iterator(path_), std::filesystem::directory_iterator()));
  }

 private:
  std::filesystem::path path_;
};

// A temporary folder for one SQLite database: path() is the file's path (not created), dir() the folder.
class TempDb {
 public:
  [[nodiscard]] std::string path() const { return (dir_ / "test.db").string(); }
  [[nodiscard]] const std::filesystem::path& dir() const { return dir_.path(); }

 private:
  TempDir dir_{"tava-db"};
};

}  // namespace tava::test

// A fresh, empty database for one test, on either store backend (used by tests/store and tests/server).
//   SQLite:     a file in the test's temporary folder.
//   PostgreSQL: a new schema in the database of $TAVA_TEST_POSTGRES_URL (set by .ci/run); the store URL sets
//               search_path to it (libpq `options=-csearch_path=…`), so tests running in parallel never see each
//               other's tables. The schema is dropped at the end of the test.
// Without TAVA_TEST_POSTGRES_URL the PostgreSQL variants skip (GTEST_SKIP in the fixtures).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <pqxx/pqxx>
#include <random>
#include <string>

namespace tava::test {

enum class Backend { sqlite, postgres };

inline const char* backend_name(Backend b) {
  return b == Backend::sqlite ? "SQLite" : "PostgreSQL";
}

// The URL of the test PostgreSQL database, if one was given.
inline std::optional<std::string> postgres_test_url() {
  const char* url = std::getenv("TAVA_TEST_POSTGRES_URL");
  if (url == nullptr || *url == '\0') return std::nullopt;
  return std::string(url);
}

inline std::string random_suffix() {
  std::random_device rd;
  return std::to_string(rd()) + std::to_string(rd());
}

class TestDatabase {
 public:
  // `dir` must exist while the database is used (the SQLite file lives there).
  TestDatabase(Backend backend, const std::filesystem::path& dir) : backend_(backend) {
    if (backend == Backend::sqlite) {
      location_ = (dir / "tava.db").string();
      return;
    }
    const auto base = postgres_test_url();
    if (!base) throw std::runtime_error("TAVA_TEST_POSTGRES_URL is not set");
    base_ = *base;
    schema_ = "tava_test_" + random_suffix();
    admin([&](pqxx::work& tx) { tx.exec("CREATE SCHEMA " + schema_); });
    location_ = with_search_path(base_, schema_);
  }
  ~TestDatabase() {
    if (schema_.empty()) return;
    try {
      admin([&](pqxx::work& tx) { tx.exec("DROP SCHEMA IF EXISTS " + schema_ + " CASCADE"); });
    } catch (...) {  // a test database left behind is harmless
    }
  }
  TestDatabase(const TestDatabase&) = delete;
  TestDatabase& operator=(const TestDatabase&) = delete;

  // What `tava serve --db` takes: the SQLite path, or the PostgreSQL URL (with search_path set to the schema).
  [[nodiscard]] const std::string& location() const { return location_; }
  [[nodiscard]] Backend backend() const { return backend_; }
  [[nodiscard]] const std::string& schema() const { return schema_; }

  // Runs `f` in a transaction on the test schema (PostgreSQL only): checks behind the store's back.
  template <class F>
  void sql(F&& f) const {
    pqxx::connection c(location_);
    pqxx::work tx(c);
    f(tx);
    tx.commit();
  }

  static std::string with_search_path(const std::string& url, const std::string& schema) {
    return url + (url.find('?') == std::string::npos ? "?" : "&") + "options=-csearch_path%3D" + schema;
  }

 private:
  template <class F>
  void admin(F&& f) const {
    pqxx::connection c(base_);
    pqxx::work tx(c);
    f(tx);
    tx.commit();
  }

  Backend backend_;
  std::string location_, base_, schema_;
};

}  // namespace tava::test

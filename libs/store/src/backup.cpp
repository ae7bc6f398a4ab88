#include "tava/store/backup.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>
#include <vector>

#include "tava/core/error.hpp"
#include "tava/store/open_store.hpp"
#include "tava/store/trial_store.hpp"

extern char** environ;

namespace tava::store {

namespace fs = std::filesystem;

namespace {

// Syncs a file (or folder) to disk; false if it cannot be opened or synced.
bool sync_path(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

// Moves the finished copy into place, durably.
void publish(const fs::path& partial, const fs::path& out) {
  if (!sync_path(partial, false)) throw StoreError("backup: cannot sync " + partial.string());
  std::error_code ec;
  fs::rename(partial, out, ec);
  if (ec)
    throw StoreError("backup: cannot rename " + partial.string() + " to " + out.string() + " (" + ec.message() + ")");
  sync_path(out.has_parent_path() ? out.parent_path() : fs::path("."), true);
}

class Handle {
 public:
  Handle(const std::string& path, int flags) {
    if (sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw StoreError("backup: cannot open " + path + " (" + why + ")");
    }
    sqlite3_busy_timeout(db_, 5000);
  }
  ~Handle() { sqlite3_close(db_); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  sqlite3* get() const { return db_; }
  // The first column of the first row of `sql`, as text.
  std::string scalar(const std::string& sql) const {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
      throw StoreError("backup: " + sql + ": " + sqlite3_errmsg(db_));
    }
    std::string out;
    if (sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0)) {
      out = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
    return out;
  }

 private:
  sqlite3* db_ = nullptr;
};

BackupResult backup_sqlite(const std::string& db, const fs::path& out, const fs::path& partial) {
  if (!fs::exists(db)) throw InvalidInput("--db: '" + db + "' does not exist");
  BackupResult r;
  r.backend = "sqlite";
  {
    const Handle source(db, SQLITE_OPEN_READONLY);
    const Handle copy(partial.string(), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    sqlite3_backup* b = sqlite3_backup_init(copy.get(), "main", source.get(), "main");
    if (b == nullptr) throw StoreError(std::string("backup: ") + sqlite3_errmsg(copy.get()));
    int rc = SQLITE_OK;
    // Every page in one step: one read transaction, so the copy is one consistent state of the database
    // (a step of some pages at a time would start over whenever the server commits in between).
    for (int tries = 0; tries < 100; ++tries) {
      rc = sqlite3_backup_step(b, -1);
      if (rc != SQLITE_BUSY && rc != SQLITE_LOCKED) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    sqlite3_backup_finish(b);
    if (rc != SQLITE_DONE) throw StoreError("backup: copying " + db + " failed (" + sqlite3_errstr(rc) + ")");
    // A self-contained file: no -wal beside it is needed.
    copy.scalar("PRAGMA journal_mode=DELETE");
    r.integrity = copy.scalar("PRAGMA integrity_check");
    if (r.integrity != "ok") throw StoreError("backup: the copy fails PRAGMA integrity_check: " + r.integrity);
    r.participants = std::stoll(copy.scalar("SELECT COUNT(*) FROM participants"));
    r.trials = std::stoll(copy.scalar("SELECT COUNT(*) FROM trials"));
  }
  publish(partial, out);
  return r;
}

BackupResult backup_postgres(const std::string& url, const fs::path& out, const fs::path& partial) {
  BackupResult r;
  r.backend = "postgresql";
  std::vector<std::string> args{"pg_dump", "--format=custom", "--no-owner", "--file=" + partial.string(),
                                "--dbname=" + url};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, "pg_dump", nullptr, nullptr, argv.data(), environ) != 0) {
    throw StoreError("backup: cannot run pg_dump (Debian's postgresql-client): is it installed?");
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::error_code ec;
    fs::remove(partial, ec);
    throw StoreError("backup: pg_dump of " + redacted(url) + " failed (exit " +
                     std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "; its message is above)");
  }
  r.integrity = "pg_dump exit 0";
  publish(partial, out);
  return r;
}

}  // namespace

BackupResult backup(const std::string& db, const std::string& out) {
  const auto start = std::chrono::steady_clock::now();
  if (out.empty()) throw InvalidInput("--out: required");
  const fs::path target(out);
  if (fs::exists(target))
    throw InvalidInput("--out: '" + out + "' exists (a backup never overwrites a file; choose another name)");
  if (target.has_parent_path() && !fs::is_directory(target.parent_path())) {
    throw InvalidInput("--out: the folder '" + target.parent_path().string() + "' does not exist");
  }
  const fs::path partial = target.string() + ".partial";
  std::error_code ec;
  fs::remove(partial, ec);
  BackupResult r;
  try {
    r = is_postgres_url(db) ? backup_postgres(db, target, partial) : backup_sqlite(db, target, partial);
  } catch (...) {
    fs::remove(partial, ec);
    throw;
  }
  r.out = out;
  r.bytes = static_cast<std::int64_t>(fs::file_size(target, ec));
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace tava::store

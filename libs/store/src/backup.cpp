#include "tava/store/backup.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/stat.h>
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

// Runs a program of PostgreSQL's client (found on PATH) and returns its exit code (-1: killed by a signal);
// its standard output into `out` when given, else the terminal's. StoreError when it cannot be started.
int run_client(const std::string& what, std::vector<std::string> args, std::string* out = nullptr) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int pipe_fd[2] = {-1, -1};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (out != nullptr) {
    if (::pipe(pipe_fd) != 0) throw StoreError(what + ": cannot make a pipe");
    posix_spawn_file_actions_adddup2(&actions, pipe_fd[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, pipe_fd[0]);
    posix_spawn_file_actions_addclose(&actions, pipe_fd[1]);
  }
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (out != nullptr) ::close(pipe_fd[1]);
  if (spawned != 0) {
    if (out != nullptr) ::close(pipe_fd[0]);
    throw StoreError(what + ": cannot run " + args[0] + " (Debian's postgresql-client): is it installed?");
  }
  if (out != nullptr) {
    char buf[4096];
    for (ssize_t n; (n = ::read(pipe_fd[0], buf, sizeof buf)) > 0;) out->append(buf, static_cast<std::size_t>(n));
    ::close(pipe_fd[0]);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

BackupResult backup_postgres(const std::string& url, const fs::path& out, const fs::path& partial) {
  BackupResult r;
  r.backend = "postgresql";
  const int rc = run_client(
      "backup", {"pg_dump", "--format=custom", "--no-owner", "--file=" + partial.string(), "--dbname=" + url});
  if (rc != 0) {
    std::error_code ec;
    fs::remove(partial, ec);
    throw StoreError("backup: pg_dump of " + redacted(url) + " failed (exit " + std::to_string(rc) +
                     "; its message is above)");
  }
  r.integrity = "pg_dump exit 0";
  publish(partial, out);
  return r;
}

// The pid of a process other than this one holding a POSIX lock on bytes [start, start + len) of `path` (SQLite's
// locks), 0 if none or the file does not exist.
pid_t lock_holder(const fs::path& path, off_t start, off_t len) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  struct flock probe {};
  probe.l_type = F_WRLCK;
  probe.l_whence = SEEK_SET;
  probe.l_start = start;
  probe.l_len = len;
  const int rc = ::fcntl(fd, F_GETLK, &probe);
  ::close(fd);
  return rc == 0 && probe.l_type != F_UNLCK ? probe.l_pid : 0;
}

// Who has the SQLite database `db` open: SQLite's unix VFS holds a read lock on byte 128 of the -shm file (its
// "dead man switch") for as long as a connection is open in WAL mode, and its locks on the database file's
// lock bytes (from 0x40000000, 512 bytes) during transactions.
pid_t sqlite_holder(const std::string& db) {
  if (const pid_t p = lock_holder(db + "-shm", 128, 1)) return p;
  return lock_holder(db, 0x40000000, 512);
}

RestoreResult restore_sqlite(const std::string& from, const std::string& db) {
  RestoreResult r;
  r.backend = "sqlite";
  if (!fs::is_regular_file(from)) throw InvalidInput("--from: '" + from + "' does not exist or is not a file");
  if (fs::exists(from + "-wal")) {
    throw InvalidInput("--from: '" + from + "' has a write-ahead log beside it (" + from +
                       "-wal): a live database, not a backup; make one with tava backup --db " + from + " --out FILE");
  }
  const fs::path target(db);
  if (target.has_parent_path() && !fs::is_directory(target.parent_path())) {
    throw InvalidInput("--db: the folder '" + target.parent_path().string() + "' does not exist");
  }
  if (const pid_t p = sqlite_holder(db)) {
    throw StateError("--db: '" + db + "' is open in process " + std::to_string(p) +
                     " (a running tava serve?); stop it, then restore");
  }
  {
    const Handle source(from, SQLITE_OPEN_READONLY);
    r.integrity_before = source.scalar("PRAGMA integrity_check");
    if (r.integrity_before != "ok") {
      throw InvalidInput("--from: '" + from + "' fails PRAGMA integrity_check (" + r.integrity_before +
                         "): not restored; take another backup");
    }
    r.participants = std::stoll(source.scalar("SELECT COUNT(*) FROM participants"));
    r.trials = std::stoll(source.scalar("SELECT COUNT(*) FROM trials"));
  }
  // The copy, with the owner and mode of the file it replaces (a restore as root keeps the server's file).
  const fs::path partial = db + ".partial";
  std::error_code ec;
  fs::remove(partial, ec);
  fs::copy_file(from, partial, ec);
  if (ec) throw StoreError("restore: cannot copy " + from + " to " + partial.string() + " (" + ec.message() + ")");
  struct stat old {};
  if (::stat(db.c_str(), &old) == 0) {
    if (::chown(partial.c_str(), old.st_uid, old.st_gid) != 0 && ::geteuid() == 0) {
      fs::remove(partial, ec);
      throw StoreError("restore: cannot give " + partial.string() + " the owner of " + db);
    }
    ::chmod(partial.c_str(), old.st_mode & 07777);
  }
  // The crash's leftovers belong to the old file: replayed onto the restored one they would corrupt it.
  for (const char* suffix : {"-wal", "-shm", "-journal"}) {
    const std::string stale = db + suffix;
    if (fs::remove(stale, ec)) r.removed.push_back(stale);
    if (ec) {
      fs::remove(partial, ec);
      throw StoreError("restore: cannot remove the stale " + stale + " (" + ec.message() + ")");
    }
  }
  publish(partial, target);
  const Handle restored(db, SQLITE_OPEN_READONLY);
  r.integrity_after = restored.scalar("PRAGMA integrity_check");
  const auto participants = std::stoll(restored.scalar("SELECT COUNT(*) FROM participants"));
  const auto trials = std::stoll(restored.scalar("SELECT COUNT(*) FROM trials"));
  if (r.integrity_after != "ok" || participants != r.participants || trials != r.trials) {
    throw StoreError("restore: the restored " + db + " fails its check (integrity_check: " + r.integrity_after + "; " +
                     std::to_string(participants) + "/" + std::to_string(r.participants) + " participants, " +
                     std::to_string(trials) + "/" + std::to_string(r.trials) + " trial rows)");
  }
  return r;
}

RestoreResult restore_postgres(const std::string& from, const std::string& url) {
  RestoreResult r;
  r.backend = "postgresql";
  if (!fs::is_regular_file(from)) throw InvalidInput("--from: '" + from + "' does not exist or is not a file");
  std::string others;
  const int q =
      run_client("restore",
                 {"psql", "--no-psqlrc", "--quiet", "--tuples-only", "--no-align", "--dbname=" + url, "--command",
                  "SELECT count(*) FROM pg_stat_activity WHERE datname = current_database() "
                  "AND pid <> pg_backend_pid() AND backend_type = 'client backend'"},
                 &others);
  if (q != 0)
    throw StoreError("restore: cannot connect to " + redacted(url) + " (psql exit " + std::to_string(q) + ")");
  while (!others.empty() && (others.back() == '\n' || others.back() == ' ')) others.pop_back();
  if (others != "0") {
    throw StateError("--db: " + others + " other client(s) are connected to " + redacted(url) +
                     " (running tava serve?); stop them, then restore");
  }
  std::string listing;
  const int list = run_client("restore", {"pg_restore", "--list", from}, &listing);
  if (list != 0) {
    throw InvalidInput("--from: '" + from + "' is not a pg_dump archive (pg_restore --list exit " +
                       std::to_string(list) + ")");
  }
  r.integrity_before = "pg_restore --list exit 0";
  const int rc = run_client("restore", {"pg_restore", "--clean", "--if-exists", "--no-owner", "--single-transaction",
                                        "--exit-on-error", "--dbname=" + url, from});
  if (rc != 0) {
    throw StoreError("restore: pg_restore into " + redacted(url) + " failed (exit " + std::to_string(rc) +
                     "; nothing was changed: one transaction; its message is above)");
  }
  r.integrity_after = "pg_restore exit 0";
  return r;
}

}  // namespace

RestoreResult restore(const std::string& from, const std::string& db) {
  const auto start = std::chrono::steady_clock::now();
  if (from.empty()) throw InvalidInput("--from: required");
  if (db.empty()) throw InvalidInput("--db: required");
  RestoreResult r = is_postgres_url(db) ? restore_postgres(from, db) : restore_sqlite(from, db);
  r.db = redacted(db);
  r.from = from;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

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

// SQLite backend of SqlStore (sql_store.hpp): one connection, serialized by the store's own mutex (so it is
// opened SQLITE_OPEN_NOMUTEX: no second lock inside SQLite); prepared statements only, cached for the life of
// the connection (the migrations, fixed DDL text from sql/, are the one use of sqlite3_exec).
//
// Durability: journal_mode=WAL, and no call returns before everything it wrote or read is on disk — as with
// synchronous=FULL, so a committed answer survives a power cut, not only a crash of the server. But the
// fsyncs are shared (group commit): the commit itself runs with synchronous=NORMAL (the WAL frames are
// written, not synced, while the connection is held), and then, with the connection released for the next
// transaction, the caller waits until one fdatasync() of the WAL file that started after its commit has
// returned; one fsync covers every commit before it. (SQLite itself still syncs the WAL before and the
// database after every checkpoint, as it does in NORMAL mode.) If the WAL file cannot be opened for syncing,
// the store falls back to synchronous=FULL, one fsync per commit. After a failed fsync the store refuses
// every further call that would need one (StoreError: the server answers 503), since what is on disk is then
// unknown.
//
// Writes are BEGIN IMMEDIATE … COMMIT: the database's write lock is held from the first statement, so
// enrolments and agent creations of every connection run one after another.
#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <map>
#include <mutex>

#include "sql_store.hpp"
#include "tava/store/open_store.hpp"

namespace tava::store {

namespace {

class SqliteStatement {
 public:
  SqliteStatement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;
  ~SqliteStatement() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  SqliteStatement& bind(const std::string& v) {
    return check(sqlite3_bind_text(stmt_, ++bound_, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  SqliteStatement& bind(const char* v) { return bind(std::string(v)); }
  SqliteStatement& bind(int v) { return check(sqlite3_bind_int(stmt_, ++bound_, v)); }
  SqliteStatement& bind(std::int64_t v) { return check(sqlite3_bind_int64(stmt_, ++bound_, v)); }
  SqliteStatement& bind(double v) { return check(sqlite3_bind_double(stmt_, ++bound_, v)); }
  SqliteStatement& bind(bool v) { return bind(v ? 1 : 0); }
  template <class T>
  SqliteStatement& bind(const std::optional<T>& v) {
    if (v) return bind(*v);
    return check(sqlite3_bind_null(stmt_, ++bound_));
  }
  // True while there is a row.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw StoreError(std::string("database: ") + sqlite3_errmsg(db_));
  }
  // Runs to completion; returns the number of changed rows.
  std::int64_t run() {
    while (step()) {
    }
    return sqlite3_changes(db_);
  }
  [[nodiscard]] bool null(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
  [[nodiscard]] std::string text(int c) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, c));
    return p == nullptr ? std::string() : std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c)));
  }
  [[nodiscard]] int integer(int c) const { return sqlite3_column_int(stmt_, c); }
  [[nodiscard]] std::int64_t int64(int c) const { return sqlite3_column_int64(stmt_, c); }
  [[nodiscard]] double real(int c) const { return sqlite3_column_double(stmt_, c); }
  [[nodiscard]] std::optional<double> optional_real(int c) const {
    return null(c) ? std::nullopt : std::optional<double>(real(c));
  }
  [[nodiscard]] std::optional<int> optional_integer(int c) const {
    return null(c) ? std::nullopt : std::optional<int>(integer(c));
  }

 private:
  SqliteStatement& check(int rc) {
    if (rc != SQLITE_OK) throw StoreError(std::string("database: bind failed: ") + sqlite3_errmsg(db_));
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_;
  int bound_ = 0;
};

// The one connection and its statements.
class SqliteConnection {
 public:
  SqliteConnection() = default;
  SqliteConnection(const SqliteConnection&) = delete;
  SqliteConnection& operator=(const SqliteConnection&) = delete;
  ~SqliteConnection() { close(); }

  void open(const std::string& path, int flags) {
    if (sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      close();
      throw StoreError(path + ": cannot open the database (" + why + ")");
    }
  }
  void close() {
    for (auto& [sql, stmt] : cache_) sqlite3_finalize(stmt);
    cache_.clear();
    if (db_ != nullptr) sqlite3_close(db_);
    db_ = nullptr;
  }

  SqliteStatement prepare(const std::string& sql) {
    auto it = cache_.find(sql);
    if (it == cache_.end()) {
      sqlite3_stmt* stmt = nullptr;
      if (sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &stmt, nullptr) != SQLITE_OK) {
        throw StoreError(std::string("database: cannot prepare a statement (") + sqlite3_errmsg(db_) + ")");
      }
      it = cache_.emplace(sql, stmt).first;
    }
    return {db_, it->second};
  }
  // Throws StoreError with SQLite's message.
  void exec_script(const std::string& sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
      const std::string why = error ? error : "unknown error";
      sqlite3_free(error);
      throw StoreError(why);
    }
  }
  void pragma(const std::string& sql, const char* expect) {
    auto q = prepare(sql);
    if (!q.step()) return;
    if (expect != nullptr && q.text(0) != expect) {
      throw StoreError("database: " + sql + " gave '" + q.text(0) + "', expected '" + expect + "'");
    }
    while (q.step()) {
    }
  }
  [[nodiscard]] sqlite3* handle() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
  std::map<std::string, sqlite3_stmt*> cache_;
};

class SqliteBackend {
 public:
  static constexpr detail::Dialect dialect{
      "strftime('%Y-%m-%dT%H:%M:%fZ','now')",
      "INSERT OR IGNORE INTO",
      "",
      "INSERT OR REPLACE INTO questionnaire_items (participant, mission, instrument, item, response, position) VALUES "
      "(?, ?, ?, ?, ?, ?)",
      "rowid",
      "+study",
      "",
      "",
      "LENGTH(CAST(detail AS BLOB))",
  };
  using Connection = SqliteConnection;

  SqliteBackend(const std::string& path, Access access) : path_(path), readonly_(access == Access::read_only) {
    conn_.open(path, readonly_ ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    // A writer of another connection (a locked database) is waited for this long, then the call fails
    // with StoreError (503: not stored).
    sqlite3_busy_timeout(conn_.handle(), 2000);
    if (readonly_) return;
    conn_.pragma("PRAGMA journal_mode=WAL", "wal");
    conn_.pragma("PRAGMA synchronous=FULL", nullptr);
    conn_.pragma("PRAGMA foreign_keys=ON", nullptr);
  }
  ~SqliteBackend() {
    conn_.close();
    if (wal_fd_ >= 0) ::close(wal_fd_);  // after sqlite3_close: no lock of SQLite's is on this file
  }
  SqliteBackend(const SqliteBackend&) = delete;
  SqliteBackend& operator=(const SqliteBackend&) = delete;

  // Group commit (see the top of the file): from here on commits are synced by wait_durable().
  void opened() {
    if (readonly_) return;
    wal_fd_ = ::open((path_ + "-wal").c_str(), O_RDWR | O_CLOEXEC);
    if (wal_fd_ >= 0) conn_.pragma("PRAGMA synchronous=NORMAL", nullptr);
  }

  template <class F>
  auto write(F&& f) -> decltype(f(std::declval<Connection&>())) {
    Call call(*this);
    Tx tx(*this);
    auto result = f(conn_);
    tx.commit();
    return result;
  }
  template <class F>
  auto read(F&& f) -> decltype(f(std::declval<Connection&>())) {
    Call call(*this);
    return f(conn_);
  }
  // One read transaction as long as a statement of f stays stepped (not reset): SqlStore::snapshot keeps its
  // first one so; this connection itself writes nothing meanwhile (the store's mutex).
  template <class F>
  auto snapshot(F&& f) -> decltype(f(std::declval<Connection&>())) {
    return read(std::forward<F>(f));
  }
  void lock_enrollment(Connection&) {}  // BEGIN IMMEDIATE holds the database's write lock
  void lock_migrations(Connection&) {}
  [[nodiscard]] bool readonly() const { return readonly_; }
  [[nodiscard]] const std::string& where() const { return path_; }

 private:
  // BEGIN IMMEDIATE … COMMIT; rolls back unless committed. A commit that changed rows counts for group commit.
  class Tx {
   public:
    explicit Tx(SqliteBackend& s) : s_(s), changes_(sqlite3_total_changes64(s.conn_.handle())) {
      s_.conn_.prepare("BEGIN IMMEDIATE").run();
    }
    Tx(const Tx&) = delete;
    Tx& operator=(const Tx&) = delete;
    void commit() {
      s_.conn_.prepare("COMMIT").run();
      done_ = true;
      if (sqlite3_total_changes64(s_.conn_.handle()) != changes_) ++s_.committed_;
    }
    ~Tx() {
      if (!done_) sqlite3_exec(s_.conn_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
    }

   private:
    SqliteBackend& s_;
    sqlite3_int64 changes_;
    bool done_ = false;
  };

  // Holds the connection for one call; when the call is done (and did not throw), releases it and waits
  // until everything committed so far, the call's own writes and whatever it read, is on disk. A failure to
  // sync is thrown from here (hence noexcept(false)): the call then fails as a whole.
  class Call {
   public:
    explicit Call(SqliteBackend& s) : s_(s), lock_(s.mutex_), exceptions_(std::uncaught_exceptions()) {}
    Call(const Call&) = delete;
    Call& operator=(const Call&) = delete;
    ~Call() noexcept(false) {
      const std::uint64_t target = s_.committed_;
      lock_.unlock();
      if (std::uncaught_exceptions() == exceptions_) s_.wait_durable(target);
    }

   private:
    SqliteBackend& s_;
    std::unique_lock<std::mutex> lock_;
    int exceptions_;
  };

  void wait_durable(std::uint64_t target) {
    if (wal_fd_ < 0) return;  // synchronous=FULL: every commit was synced by SQLite
    std::unique_lock lock(sync_mutex_);
    while (durable_ < target) {
      if (sync_failed_)
        throw StoreError("database: an earlier fsync of the write-ahead log failed; restart the server");
      if (syncing_) {
        sync_cv_.wait(lock);
        continue;
      }
      syncing_ = true;
      const std::uint64_t upto = committed_;
      lock.unlock();
      const int rc = ::fdatasync(wal_fd_);
      const int error = errno;
      lock.lock();
      syncing_ = false;
      if (rc != 0)
        sync_failed_ = true;
      else
        durable_ = std::max(durable_, upto);
      sync_cv_.notify_all();
      if (rc != 0)
        throw StoreError(std::string("database: cannot sync the write-ahead log (") + std::strerror(error) + ")");
    }
  }

  std::string path_;
  bool readonly_;
  Connection conn_;
  std::mutex mutex_;
  // Group commit: commits counted under mutex_; durable_ = the count covered by the last fdatasync.
  int wal_fd_ = -1;
  std::atomic<std::uint64_t> committed_{0};
  std::mutex sync_mutex_;
  std::condition_variable sync_cv_;
  std::uint64_t durable_ = 0;
  bool syncing_ = false, sync_failed_ = false;
};

using SqliteStore = detail::SqlStore<SqliteBackend>;

}  // namespace

std::unique_ptr<TrialStore> open_sqlite_store(const std::string& path) {
  return std::make_unique<SqliteStore>(detail::migrations(), path, Access::read_write);
}
std::unique_ptr<TrialStore> open_sqlite_store(const std::string& path, Access access) {
  return std::make_unique<SqliteStore>(detail::migrations(), path, access);
}

std::vector<std::string> integrity_problems(const std::string& db) {
  if (is_postgres_url(db)) return {};
  SqliteConnection conn;
  conn.open(db, SQLITE_OPEN_READONLY);
  sqlite3_busy_timeout(conn.handle(), 2000);
  std::vector<std::string> problems;
  auto q = conn.prepare("PRAGMA quick_check");
  while (q.step()) {
    if (q.text(0) != "ok") problems.push_back(q.text(0));
  }
  return problems;
}

int schema_version() {
  return detail::last_version(detail::migrations());
}

}  // namespace tava::store

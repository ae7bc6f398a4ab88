// PostgreSQL backend of SqlStore (sql_store.hpp; libpqxx 6.4): a small pool of connections per store (per server
// process), each call on one connection, leased for the call and passed to it; several server processes share
// one database. Statements are prepared once per connection (the `?` of sql_store.hpp become $1, $2, …).
//
// Transactions: READ COMMITTED, one per write, committed before the call returns (PostgreSQL's default
// synchronous_commit=on: the commit record is flushed to the WAL before the commit returns). Once-only writes
// are INSERT … ON CONFLICT DO NOTHING, or UPDATE … WHERE <not yet answered>: of two concurrent sends of one
// answer (even through two processes) exactly one changes a row, the other sees `inserted == false`.
//
// Enrolment across processes: the transaction first takes pg_advisory_xact_lock(kEnrollLock), so enrolments
// run one after another database-wide. Under READ COMMITTED every statement takes a fresh snapshot, so the
// row counts read after the lock was granted include every enrolment committed before it (the lock is
// released at commit): two processes never choose from the same counts, and MAX(seq) + 1 never repeats.
// Serialization failures and deadlocks (not expected with this scheme) are retried a few times.
//
// Parameters are sent as text (doubles in shortest round-trip form, std::to_chars) and read back with
// std::from_chars, so a double comes back bit-identical, as it does from SQLite.
#include <charconv>
#include <condition_variable>
#include <cstdlib>
#include <map>
#include <mutex>
#include <pqxx/pqxx>
#include <system_error>
#include <utility>

#include "sql_store.hpp"
#include "tava/store/open_store.hpp"

namespace tava::store {

namespace detail {
const std::vector<Migration>& postgres_migrations();  // generated from sql/postgres/ (embed_sql.cmake)
}  // namespace detail

namespace {

constexpr const char* kNow = "to_char(now() AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"')";
constexpr long long kEnrollLock = 0x7461766101;   // "tava" 01: enrolment (Latin-square rows, seq)
constexpr long long kMigrateLock = 0x7461766102;  // "tava" 02: migrations
constexpr int kAttempts = 5;
constexpr int kPoolSize = 8;  // connections per store (per server process)

// Positional parameters ($1, $2, …) as text; std::nullopt is SQL NULL.
class Params {
 public:
  Params& operator()(const std::string& v) {
    values_.emplace_back(v);
    return *this;
  }
  Params& operator()(const char* v) { return (*this)(std::string(v)); }
  Params& operator()(int v) { return (*this)(std::to_string(v)); }
  Params& operator()(long long v) { return (*this)(std::to_string(v)); }
  Params& operator()(long v) { return (*this)(std::to_string(v)); }
  Params& operator()(bool v) { return (*this)(v ? 1 : 0); }
  Params& operator()(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return (*this)(std::string(buf, r.ptr));
  }
  template <class T>
  Params& operator()(const std::optional<T>& v) {
    if (v) return (*this)(*v);
    values_.emplace_back(std::nullopt);
    return *this;
  }
  [[nodiscard]] std::vector<const char*> pointers() const {
    std::vector<const char*> out;
    out.reserve(values_.size());
    for (const auto& v : values_) out.push_back(v ? v->c_str() : nullptr);
    return out;
  }

 private:
  std::vector<std::optional<std::string>> values_;
};

std::string pg_text(const pqxx::field& f) {
  return f.is_null() ? std::string() : std::string(f.c_str(), f.size());
}
long long pg_int64(const pqxx::field& f) {
  long long v = 0;
  const char* s = f.c_str();
  std::from_chars(s, s + f.size(), v);
  return v;
}
int pg_integer(const pqxx::field& f) {
  return static_cast<int>(pg_int64(f));
}
double pg_real(const pqxx::field& f) {
  double v = 0.0;
  const char* s = f.c_str();
  const auto r = std::from_chars(s, s + f.size(), v);
  if (r.ec != std::errc()) v = std::strtod(s, nullptr);  // Infinity, NaN
  return v;
}

}  // namespace

namespace {

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// `?` placeholders (outside quoted text) → $1, $2, …
std::string numbered_placeholders(const std::string& sql) {
  std::string out;
  out.reserve(sql.size() + 16);
  int n = 0;
  char quote = 0;
  for (const char c : sql) {
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '?') {
      out += '$';
      out += std::to_string(++n);
      continue;
    }
    out += c;
  }
  return out;
}

// A connection of the pool with the names of the statements prepared on it.
struct PooledConnection {
  std::unique_ptr<pqxx::connection> connection;
  std::map<std::string, std::string> prepared;  // SQL → statement name
};

// A prepared statement with its parameters; runs at the first step() or run().
class PgStatement {
 public:
  PgStatement(pqxx::transaction_base& tx, const std::string& name) : tx_(tx), name_(name) {}
  template <class T>
  PgStatement& bind(const T& v) {
    params_(v);
    return *this;
  }
  bool step() {
    if (!executed_) {
      execute();
    } else if (row_ < result_.size()) {
      ++row_;
    }
    return row_ < result_.size();
  }
  std::int64_t run() {
    if (!executed_) execute();
    return result_.affected_rows();
  }
  [[nodiscard]] bool null(int c) const { return field(c).is_null(); }
  [[nodiscard]] std::string text(int c) const { return pg_text(field(c)); }
  [[nodiscard]] int integer(int c) const { return pg_integer(field(c)); }
  [[nodiscard]] std::int64_t int64(int c) const { return pg_int64(field(c)); }
  [[nodiscard]] double real(int c) const { return pg_real(field(c)); }
  [[nodiscard]] std::optional<double> optional_real(int c) const {
    return null(c) ? std::nullopt : std::optional<double>(real(c));
  }
  [[nodiscard]] std::optional<int> optional_integer(int c) const {
    return null(c) ? std::nullopt : std::optional<int>(integer(c));
  }

 private:
  void execute() {
    const auto ptrs = params_.pointers();
    result_ = tx_.exec_prepared(name_, pqxx::prepare::make_dynamic_params(ptrs));
    executed_ = true;
    row_ = 0;
  }
  [[nodiscard]] pqxx::field field(int c) const { return result_[row_][c]; }

  pqxx::transaction_base& tx_;
  const std::string& name_;
  Params params_;
  pqxx::result result_;
  pqxx::result::size_type row_ = 0;
  bool executed_ = false;
};

// The connection leased to one call, in that call's transaction.
class PgConnection {
 public:
  PgConnection(PooledConnection& conn, pqxx::transaction_base& tx) : conn_(conn), tx_(tx) {}
  PgStatement prepare(const std::string& sql) {
    auto it = conn_.prepared.find(sql);
    if (it == conn_.prepared.end()) {
      std::string name = "tava_s" + std::to_string(conn_.prepared.size() + 1);
      conn_.connection->prepare(name, numbered_placeholders(sql));
      it = conn_.prepared.emplace(sql, std::move(name)).first;
    }
    return {tx_, it->second};
  }
  // Throws StoreError with PostgreSQL's message.
  void exec_script(const std::string& sql) {
    try {
      tx_.exec(sql);
    } catch (const pqxx::sql_error& e) {
      throw StoreError(trim(e.what()));
    }
  }

 private:
  PooledConnection& conn_;
  pqxx::transaction_base& tx_;
};

class PostgresBackend {
 public:
  static constexpr detail::Dialect dialect{
      kNow,
      "INSERT INTO",
      " ON CONFLICT DO NOTHING",
      // SQLite's INSERT OR REPLACE: a replaced item moves to the end of the order (a new seq), as its rowid would.
      "INSERT INTO questionnaire_items (participant, mission, instrument, item, response, position) VALUES (?, ?, ?, "
      "?, ?, ?) ON CONFLICT (participant, mission, instrument, item) DO UPDATE SET response = EXCLUDED.response, "
      "position = EXCLUDED.position, seq = EXCLUDED.seq",
      "seq",
      "study",
      // Creations with one credential wait for each other, in every server process; under READ COMMITTED the
      // count that follows then sees every agent committed before the lock was granted.
      " FOR UPDATE",
      "postgres/",
      "OCTET_LENGTH(detail)",
  };
  using Connection = PgConnection;

  PostgresBackend(std::string url, Access access) : url_(std::move(url)), readonly_(access == Access::read_only) {}

  // One transaction: f(connection), then COMMIT. Serialization failures and deadlocks are retried; every other
  // database error is a StoreError (InvalidInput and other tava errors thrown by f pass through).
  template <class F>
  auto write(F&& f) -> decltype(f(std::declval<Connection&>())) {
    return run<pqxx::work>(std::forward<F>(f));
  }
  // Reads: one statement each (or a few, each on committed data), without BEGIN/COMMIT round trips.
  template <class F>
  auto read(F&& f) -> decltype(f(std::declval<Connection&>())) {
    return run<pqxx::nontransaction>(std::forward<F>(f));
  }
  // REPEATABLE READ: the reads see one snapshot, whatever another server process commits meanwhile.
  // (Measured: the same throughput as one statement returning the missions and trials as JSON.)
  template <class F>
  auto snapshot(F&& f) -> decltype(f(std::declval<Connection&>())) {
    return run<pqxx::transaction<pqxx::repeatable_read, pqxx::read_only>>(std::forward<F>(f));
  }
  void lock_enrollment(Connection& c) { c.prepare("SELECT pg_advisory_xact_lock(?)").bind(kEnrollLock).run(); }
  void lock_migrations(Connection& c) { c.prepare("SELECT pg_advisory_xact_lock(?)").bind(kMigrateLock).run(); }
  void opened() {}
  [[nodiscard]] bool readonly() const { return readonly_; }
  [[nodiscard]] std::string where() const { return redacted(url_); }

 private:
  // A pool of up to kPoolSize connections, opened on demand: calls of different participants (the service runs
  // them in parallel) overlap their round trips, and PostgreSQL flushes their commits to the WAL together.
  // A connection that broke is dropped; the next call opens a new one.
  class Lease {
   public:
    Lease(PostgresBackend& store, std::unique_ptr<PooledConnection> conn) : store_(store), conn_(std::move(conn)) {}
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() { store_.give_back(std::move(conn_), broken_); }
    PooledConnection& get() { return *conn_; }
    void broken() { broken_ = true; }

   private:
    PostgresBackend& store_;
    std::unique_ptr<PooledConnection> conn_;
    bool broken_ = false;
  };

  Lease lease() {
    std::unique_lock lock(pool_mutex_);
    pool_cv_.wait(lock, [&] { return !idle_.empty() || open_ < kPoolSize; });
    if (!idle_.empty()) {
      auto conn = std::move(idle_.back());
      idle_.pop_back();
      return {*this, std::move(conn)};
    }
    ++open_;
    lock.unlock();
    auto conn = std::make_unique<PooledConnection>();
    try {
      conn->connection = std::make_unique<pqxx::connection>(url_);
      if (readonly_) pqxx::nontransaction(*conn->connection).exec("SET default_transaction_read_only = on");
    } catch (const std::exception& e) {
      give_back(nullptr, true);
      throw StoreError(redacted(url_) + ": cannot connect to PostgreSQL (" + trim(e.what()) + ")");
    }
    return {*this, std::move(conn)};
  }
  void give_back(std::unique_ptr<PooledConnection> conn, bool broken) {
    {
      std::lock_guard lock(pool_mutex_);
      if (conn && !broken && conn->connection->is_open()) {
        idle_.push_back(std::move(conn));
      } else {
        --open_;
      }
    }
    pool_cv_.notify_one();
  }

  template <class Tx, class F>
  auto run(F&& f) -> decltype(f(std::declval<Connection&>())) {
    for (int attempt = 1;; ++attempt) {
      Lease conn = lease();
      try {
        Tx tx(*conn.get().connection);
        Connection c(conn.get(), tx);
        auto result = f(c);
        tx.commit();
        return result;
      } catch (const pqxx::transaction_rollback& e) {  // serialization_failure, deadlock_detected
        if (attempt >= kAttempts) throw StoreError(std::string("database: ") + trim(e.what()));
      } catch (const pqxx::broken_connection& e) {
        conn.broken();
        throw StoreError(redacted(url_) + ": lost the connection to PostgreSQL (" + trim(e.what()) + ")");
      } catch (const pqxx::in_doubt_error& e) {
        conn.broken();
        throw StoreError(redacted(url_) + ": the commit's outcome is unknown (" + trim(e.what()) + ")");
      } catch (const pqxx::sql_error& e) {
        throw StoreError(std::string("database: ") + trim(e.what()));
      } catch (const pqxx::failure& e) {
        throw StoreError(std::string("database: ") + trim(e.what()));
      }
    }
  }

  std::string url_;
  bool readonly_;
  std::mutex pool_mutex_;
  std::condition_variable pool_cv_;
  std::vector<std::unique_ptr<PooledConnection>> idle_;
  int open_ = 0;  // connections leased or idle
};

}  // namespace

std::unique_ptr<TrialStore> open_postgres_store(const std::string& url) {
  return open_postgres_store(url, Access::read_write);
}
std::unique_ptr<TrialStore> open_postgres_store(const std::string& url, Access access) {
  return std::make_unique<detail::SqlStore<PostgresBackend>>(detail::postgres_migrations(), url, access);
}

}  // namespace tava::store

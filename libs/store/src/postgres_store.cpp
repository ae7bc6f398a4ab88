// PostgreSQL implementation of TrialStore (libpqxx 6.4): a small pool of connections per store (per server
// process), each call on one connection; several server processes share one database.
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

#include "migrations.hpp"
#include "tava/store/open_store.hpp"
#include "tava/store/trial_store.hpp"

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

std::string text(const pqxx::field& f) { return f.is_null() ? std::string() : std::string(f.c_str(), f.size()); }
long long int64(const pqxx::field& f) {
  long long v = 0;
  const char* s = f.c_str();
  std::from_chars(s, s + f.size(), v);
  return v;
}
int integer(const pqxx::field& f) { return static_cast<int>(int64(f)); }
double real(const pqxx::field& f) {
  double v = 0.0;
  const char* s = f.c_str();
  const auto r = std::from_chars(s, s + f.size(), v);
  if (r.ec != std::errc()) v = std::strtod(s, nullptr);  // Infinity, NaN
  return v;
}
std::optional<double> optional_real(const pqxx::field& f) {
  return f.is_null() ? std::nullopt : std::optional<double>(real(f));
}
std::optional<int> optional_integer(const pqxx::field& f) {
  return f.is_null() ? std::nullopt : std::optional<int>(integer(f));
}

}  // namespace

std::string redacted(const std::string& db) {
  if (!is_postgres_url(db)) return db;
  const auto scheme = db.find("://") + 3;
  const auto at = db.find('@', scheme);
  if (at == std::string::npos) return db;
  const auto colon = db.find(':', scheme);
  if (colon == std::string::npos || colon > at) return db;
  return db.substr(0, colon + 1) + "***" + db.substr(at);
}

bool is_postgres_url(const std::string& db) {
  return db.rfind("postgresql://", 0) == 0 || db.rfind("postgres://", 0) == 0;
}

namespace {

class PostgresStore final : public TrialStore {
 public:
  explicit PostgresStore(std::string url) : url_(std::move(url)) { migrate(); }

  void register_study(const std::string& id, const std::string& definition) override {
    write([&](pqxx::transaction_base& tx) {
      // Two servers starting at once: the second INSERT does nothing, then both compare with the stored one.
      exec(tx, std::string("INSERT INTO studies (id, definition, created_at) VALUES ($1, $2, ") + kNow +
                   ") ON CONFLICT (id) DO NOTHING",
           Params()(id)(definition));
      const auto r = exec(tx, "SELECT definition FROM studies WHERE id = $1", Params()(id));
      if (text(r[0][0]) != definition) {
        throw InvalidInput("study '" + id +
                           "': the database holds participants of another definition of this study; give the "
                           "changed study a new name, or use another --db");
      }
      return true;
    });
  }

  EnrollResult enroll(const NewParticipant& p, int rows,
                      const std::function<int(const std::vector<int>&)>& choose_row) override {
    return write([&](pqxx::transaction_base& tx) -> EnrollResult {
      exec(tx, "SELECT pg_advisory_xact_lock($1)", Params()(kEnrollLock));
      if (p.recruitment_key) {
        const auto r = exec(tx, participant_select() + " WHERE study = $1 AND recruitment_key = $2",
                            Params()(p.study)(*p.recruitment_key));
        if (!r.empty()) return {read_participant(r[0]), false};
      }
      std::vector<int> counts(static_cast<std::size_t>(rows), 0);
      for (const auto& row : exec(tx,
                                  "SELECT latin_row, step, COUNT(*) FROM participants WHERE study = $1 AND pilot = $2 "
                                  "AND excluded = 0 GROUP BY latin_row, step",
                                  Params()(p.study)(p.pilot))) {
        const int r = integer(row[0]);
        if (r >= 0 && r < rows && !is_free_step(p, text(row[1]))) counts[static_cast<std::size_t>(r)] += integer(row[2]);
      }
      const int row = choose_row(counts);
      const long long seq = int64(exec(tx, "SELECT COALESCE(MAX(seq), 0) + 1 FROM participants", Params())[0][0]);
      char id[32];
      std::snprintf(id, sizeof id, "p%05lld", seq);
      const auto r = exec(tx,
                          std::string("INSERT INTO participants (seq, id, study, token, recruitment_key, recruitment, "
                                      "pilot, latin_row, step, mission, site, credential, created_at, updated_at) "
                                      "VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, ") +
                              kNow + ", " + kNow + ") RETURNING " + participant_columns(),
                          Params()(seq)(std::string(id))(p.study)(p.token)(p.recruitment_key)(p.recruitment)(p.pilot)(
                              row)(p.progress.step)(p.progress.mission)(p.progress.site)(p.credential));
      return {read_participant(r[0]), true};
    });
  }

  std::optional<ParticipantRecord> participant_by_token(const std::string& token) override {
    return one_participant(" WHERE token = $1", token);
  }
  std::optional<ParticipantRecord> participant(const std::string& id) override {
    return one_participant(" WHERE id = $1", id);
  }
  std::vector<ParticipantRecord> participants(const std::string& study, std::int64_t after_seq) override {
    return read([&](pqxx::transaction_base& tx) {
      std::vector<ParticipantRecord> out;
      for (const auto& row : exec(tx, participant_select() + " WHERE study = $1 AND seq > $2 ORDER BY seq",
                                  Params()(study)(static_cast<long long>(after_seq)))) {
        out.push_back(read_participant(row));
      }
      return out;
    });
  }
  bool set_excluded(const std::string& id, bool excluded) override {
    return write([&](pqxx::transaction_base& tx) {
      return exec(tx, std::string("UPDATE participants SET excluded = $1, updated_at = ") + kNow + " WHERE id = $2",
                  Params()(excluded)(id))
                 .affected_rows() > 0;
    });
  }

  bool put_answer(const std::string& participant, const std::string& kind, const std::string& payload,
                  const std::vector<QuestionnaireItem>& items, const Progress& next) override {
    return write([&](pqxx::transaction_base& tx) {
      const auto n = exec(tx,
                          std::string("INSERT INTO answers (participant, kind, payload, created_at) VALUES ($1, $2, "
                                      "$3, ") +
                              kNow + ") ON CONFLICT DO NOTHING",
                          Params()(participant)(kind)(payload))
                         .affected_rows();
      if (n == 0) return false;
      insert_items(tx, items);
      set_progress(tx, participant, next);
      return true;
    });
  }
  std::optional<std::string> answer(const std::string& participant, const std::string& kind) override {
    return read([&](pqxx::transaction_base& tx) -> std::optional<std::string> {
      const auto r =
          exec(tx, "SELECT payload FROM answers WHERE participant = $1 AND kind = $2", Params()(participant)(kind));
      if (r.empty()) return std::nullopt;
      return text(r[0][0]);
    });
  }

  bool start_mission(const MissionRecord& m, const std::vector<QuestionnaireItem>& items,
                     const Progress& next) override {
    return write([&](pqxx::transaction_base& tx) {
      const auto n =
          exec(tx,
               std::string("INSERT INTO missions (participant, position, strategy, layout_seed, preference_health, "
                           "initial_trust, measures, started_at) VALUES ($1, $2, $3, $4, $5, $6, NULL, ") +
                   kNow + ") ON CONFLICT DO NOTHING",
               Params()(m.participant)(m.position)(m.strategy)(static_cast<long long>(m.layout_seed))(
                   m.preference_health)(m.initial_trust))
              .affected_rows();
      if (n == 0) return false;
      insert_items(tx, items);
      set_progress(tx, m.participant, next);
      return true;
    });
  }
  std::vector<MissionRecord> missions(const std::string& participant) override {
    return read([&](pqxx::transaction_base& tx) { return read_missions(tx, participant); });
  }
  std::vector<MissionRecord> read_missions(pqxx::transaction_base& tx, const std::string& participant) {
    std::vector<MissionRecord> out;
    for (const auto& q : exec(tx,
                              "SELECT participant, position, strategy, layout_seed, preference_health, "
                              "initial_trust, measures FROM missions WHERE participant = $1 ORDER BY position",
                              Params()(participant))) {
      out.push_back({text(q[0]), integer(q[1]), text(q[2]), static_cast<std::uint64_t>(int64(q[3])), real(q[4]),
                     real(q[5]), text(q[6])});
    }
    return out;
  }

  bool put_choice(const TrialRecord& t, const Progress& next) override {
    return write([&](pqxx::transaction_base& tx) {
      const auto n = exec(tx,
                          std::string("INSERT INTO trials (participant, mission, site, after_scan, recommendation, "
                                      "action, threat, decision_ms, chosen_at) VALUES ($1, $2, $3, $4, $5, $6, $7, "
                                      "$8, ") +
                              kNow + ") ON CONFLICT DO NOTHING",
                          Params()(t.participant)(t.mission)(t.site)(t.after_scan)(t.recommendation)(t.action)(
                              t.threat)(t.decision_ms))
                         .affected_rows();
      if (n == 0) return false;
      set_progress(tx, t.participant, next);
      return true;
    });
  }
  bool put_trust_report(const std::string& participant, int mission, int site, double trust_report,
                        const std::string& record, const std::optional<std::string>& mission_measures,
                        const Progress& next) override {
    return write([&](pqxx::transaction_base& tx) {
      const auto n = exec(tx,
                          std::string("UPDATE trials SET trust_report = $1, record = $2, reported_at = ") + kNow +
                              " WHERE participant = $3 AND mission = $4 AND site = $5 AND trust_report IS NULL",
                          Params()(trust_report)(record)(participant)(mission)(site))
                         .affected_rows();
      if (n == 0) return false;
      if (mission_measures) {
        exec(tx, "UPDATE missions SET measures = $1 WHERE participant = $2 AND position = $3",
             Params()(*mission_measures)(participant)(mission));
      }
      set_progress(tx, participant, next);
      return true;
    });
  }
  std::vector<TrialRecord> trials(const std::string& participant) override {
    return read([&](pqxx::transaction_base& tx) { return read_trials(tx, participant); });
  }
  // REPEATABLE READ: the three reads see one snapshot, whatever another server process commits meanwhile.
  // (Measured: the same throughput as one statement returning the missions and trials as JSON.)
  std::optional<ParticipantSnapshot> snapshot(const std::string& id) override {
    using Snapshot = pqxx::transaction<pqxx::repeatable_read, pqxx::read_only>;
    return run<Snapshot>([&](pqxx::transaction_base& tx) -> std::optional<ParticipantSnapshot> {
      const auto r = exec(tx, participant_select() + " WHERE id = $1", Params()(id));
      if (r.empty()) return std::nullopt;
      ParticipantSnapshot out{read_participant(r[0]), read_missions(tx, id), read_trials(tx, id, false)};
      return out;
    });
  }
  std::vector<TrialRecord> read_trials(pqxx::transaction_base& tx, const std::string& participant,
                                       bool with_record = true) {
    std::vector<TrialRecord> out;
    for (const auto& q : exec(tx,
                              std::string("SELECT participant, mission, site, after_scan, recommendation, action, "
                                          "threat, decision_ms, trust_report, ") +
                                  (with_record ? "record" : "''") +
                                  " FROM trials WHERE participant = $1 ORDER BY mission, site",
                              Params()(participant))) {
      out.push_back({text(q[0]), integer(q[1]), integer(q[2]), real(q[3]), integer(q[4]), integer(q[5]),
                     integer(q[6]), optional_real(q[7]), optional_real(q[8]), text(q[9])});
    }
    return out;
  }


  bool put_questionnaire(const std::string& participant, const std::string& kind, int mission,
                         const std::vector<QuestionnaireItem>& items, const std::string& mission_measures,
                         const Progress& next) override {
    return write([&](pqxx::transaction_base& tx) {
      const auto n = exec(tx,
                          std::string("INSERT INTO answers (participant, kind, payload, created_at) VALUES ($1, $2, "
                                      "'{}', ") +
                              kNow + ") ON CONFLICT DO NOTHING",
                          Params()(participant)(kind))
                         .affected_rows();
      if (n == 0) return false;
      insert_items(tx, items);
      exec(tx, "UPDATE missions SET measures = $1 WHERE participant = $2 AND position = $3",
           Params()(mission_measures)(participant)(mission));
      set_progress(tx, participant, next);
      return true;
    });
  }
  std::vector<QuestionnaireItem> questionnaire_items(const std::string& participant) override {
    return read([&](pqxx::transaction_base& tx) {
      std::vector<QuestionnaireItem> out;
      for (const auto& q : exec(tx,
                                "SELECT participant, mission, instrument, item, response FROM questionnaire_items "
                                "WHERE participant = $1 ORDER BY mission, seq",
                                Params()(participant))) {
        out.push_back({text(q[0]), integer(q[1]), text(q[2]), text(q[3]), text(q[4])});
      }
      return out;
    });
  }

  AgentCreation create_agent(const AgentRecord& a, int max_agents) override {
    return write([&](pqxx::transaction_base& tx) {
      if (a.credential) {
        // FOR UPDATE: creations with one credential run one after another, in every server process; under
        // READ COMMITTED the count below then sees every agent committed before the lock was granted.
        const auto c = exec(tx, "SELECT revoked_at IS NOT NULL FROM credentials WHERE id = $1 FOR UPDATE",
                            Params()(*a.credential));
        if (c.empty() || text(c[0][0]) != "f") return AgentCreation::revoked;
        const auto n = int64(exec(tx, "SELECT COUNT(*) FROM agents WHERE credential = $1", Params()(*a.credential))[0][0]);
        if (n >= max_agents) return AgentCreation::at_cap;
      }
      exec(tx,
           std::string("INSERT INTO agents (id, token, study, participant, strategy, initial_trust, config, "
                       "credential, created_at) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, ") +
               kNow + ")",
           Params()(a.id)(a.token)(a.study)(a.participant)(a.strategy)(a.initial_trust)(a.config)(a.credential));
      return AgentCreation::created;
    });
  }
  std::optional<AgentRecord> agent(const std::string& id) override {
    return read([&](pqxx::transaction_base& tx) -> std::optional<AgentRecord> {
      const auto r = exec(tx,
                          "SELECT id, token, study, participant, strategy, initial_trust, config, credential FROM "
                          "agents WHERE id = $1",
                          Params()(id));
      if (r.empty()) return std::nullopt;
      const auto q = r[0];
      AgentRecord a{text(q[0]), text(q[1]), text(q[2]), text(q[3]), text(q[4]), real(q[5]), text(q[6]), std::nullopt};
      if (!q[7].is_null()) a.credential = text(q[7]);
      return a;
    });
  }
  bool put_agent_scan(const std::string& agent, int site, double after_scan) override {
    return write([&](pqxx::transaction_base& tx) {
      return exec(tx,
                  "INSERT INTO agent_sites (agent, site, after_scan) VALUES ($1, $2, $3) ON CONFLICT DO NOTHING",
                  Params()(agent)(site)(after_scan))
                 .affected_rows() > 0;
    });
  }
  bool put_agent_outcome(const std::string& agent, int site, int action, int threat, double trust_report,
                         const std::string& record) override {
    return write([&](pqxx::transaction_base& tx) {
      return exec(tx,
                  "UPDATE agent_sites SET action = $1, threat = $2, trust_report = $3, record = $4 WHERE agent = $5 "
                  "AND site = $6 AND record IS NULL",
                  Params()(action)(threat)(trust_report)(record)(agent)(site))
                 .affected_rows() > 0;
    });
  }
  std::vector<AgentSiteRecord> agent_sites(const std::string& agent) override {
    return read([&](pqxx::transaction_base& tx) {
      std::vector<AgentSiteRecord> out;
      for (const auto& q : exec(tx,
                                "SELECT agent, site, after_scan, action, threat, trust_report, record FROM agent_sites "
                                "WHERE agent = $1 ORDER BY site",
                                Params()(agent))) {
        out.push_back({text(q[0]), integer(q[1]), real(q[2]), optional_integer(q[3]), optional_integer(q[4]),
                       optional_real(q[5]), text(q[6])});
      }
      return out;
    });
  }

  std::vector<TrialTimes> trial_times(const std::string& study) override {
    return read([&](pqxx::transaction_base& tx) {
      std::vector<TrialTimes> out;
      for (const auto& q : exec(tx,
                                "SELECT t.participant, t.mission, t.site, t.chosen_at, t.reported_at FROM participants p "
                                "JOIN trials t ON t.participant = p.id WHERE p.study = $1 ORDER BY t.participant, "
                                "t.mission, t.site",
                                Params()(study))) {
        TrialTimes t{text(q[0]), integer(q[1]), integer(q[2]), text(q[3]), std::nullopt};
        if (!q[4].is_null()) t.reported_at = text(q[4]);
        out.push_back(std::move(t));
      }
      return out;
    });
  }
  std::map<std::string, std::string> answer_times(const std::string& study, const std::string& kind) override {
    return read([&](pqxx::transaction_base& tx) {
      std::map<std::string, std::string> out;
      for (const auto& q : exec(tx,
                                "SELECT a.participant, a.created_at FROM participants p JOIN answers a ON "
                                "a.participant = p.id WHERE p.study = $1 AND a.kind = $2",
                                Params()(study)(kind))) {
        out[text(q[0])] = text(q[1]);
      }
      return out;
    });
  }

  CredentialRecord put_credential(const CredentialRecord& c) override {
    return write([&](pqxx::transaction_base& tx) {
      exec(tx,
           std::string("INSERT INTO credentials (id, kind, study, hash, origin, label, max_agents, max_sites, "
                       "created_at) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, ") +
               kNow + ") ON CONFLICT (study, hash) DO UPDATE SET label = EXCLUDED.label, max_agents = "
                      "EXCLUDED.max_agents, max_sites = EXCLUDED.max_sites",
           Params()(c.id)(c.kind)(c.study)(c.hash)(c.origin)(c.label)(c.max_agents)(c.max_sites));
      const auto r = exec(tx, credential_select() + " WHERE c.study = $1 AND c.hash = $2", Params()(c.study)(c.hash));
      return read_credential(r[0]);
    });
  }
  std::vector<CredentialRecord> credentials(const std::string& study, const std::string& kind) override {
    return read([&](pqxx::transaction_base& tx) {
      std::vector<CredentialRecord> out;
      for (const auto& q : exec(tx, credential_select() + " WHERE c.study = $1 AND c.kind = $2 ORDER BY c.created_at, c.id",
                                Params()(study)(kind))) {
        out.push_back(read_credential(q));
      }
      return out;
    });
  }
  bool revoke_credential(const std::string& study, const std::string& id) override {
    return write([&](pqxx::transaction_base& tx) {
      return exec(tx,
                  std::string("UPDATE credentials SET revoked_at = COALESCE(revoked_at, ") + kNow +
                      ") WHERE study = $1 AND id = $2",
                  Params()(study)(id))
                 .affected_rows() > 0;
    });
  }

 private:
  // A pool of up to kPoolSize connections, opened on demand: calls of different participants (the service runs
  // them in parallel) overlap their round trips, and PostgreSQL flushes their commits to the WAL together.
  // A connection that broke is dropped; the next call opens a new one.
  struct Conn {
    std::unique_ptr<pqxx::connection> connection;
    std::map<std::string, std::string> prepared;  // SQL → statement name
  };
  class Lease {
   public:
    Lease(PostgresStore& store, std::unique_ptr<Conn> conn) : store_(store), conn_(std::move(conn)) { current_ = conn_.get(); }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() {
      current_ = nullptr;
      store_.give_back(std::move(conn_), broken_);
    }
    pqxx::connection& connection() { return *conn_->connection; }
    void broken() { broken_ = true; }

   private:
    PostgresStore& store_;
    std::unique_ptr<Conn> conn_;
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
    auto conn = std::make_unique<Conn>();
    try {
      conn->connection = std::make_unique<pqxx::connection>(url_);
    } catch (const std::exception& e) {
      give_back(nullptr, true);
      throw StoreError(redacted(url_) + ": cannot connect to PostgreSQL (" + trim(e.what()) + ")");
    }
    return {*this, std::move(conn)};
  }
  void give_back(std::unique_ptr<Conn> conn, bool broken) {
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

  // Runs `sql` as a prepared statement (prepared once per connection) on the leased connection of this call.
  pqxx::result exec(pqxx::transaction_base& tx, const std::string& sql, const Params& params) {
    Conn& conn = *current_;
    auto it = conn.prepared.find(sql);
    if (it == conn.prepared.end()) {
      std::string name = std::to_string(conn.prepared.size() + 1);
      name.insert(0, "tava_s");
      conn.connection->prepare(name, sql);
      it = conn.prepared.emplace(sql, name).first;
    }
    const auto ptrs = params.pointers();
    return tx.exec_prepared(it->second, pqxx::prepare::make_dynamic_params(ptrs));
  }

  // One transaction: f(tx), then COMMIT. Serialization failures and deadlocks are retried; every other
  // database error is a StoreError (InvalidInput and other tava errors thrown by f pass through).
  template <class F>
  auto write(F&& f) -> decltype(f(std::declval<pqxx::transaction_base&>())) {
    return run<pqxx::work>(std::forward<F>(f));
  }
  template <class Tx, class F>
  auto run(F&& f) -> decltype(f(std::declval<pqxx::transaction_base&>())) {
    for (int attempt = 1;; ++attempt) {
      Lease conn = lease();
      try {
        Tx tx(conn.connection());
        auto result = f(tx);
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
  // Reads: one statement each (or a few, each on committed data), without BEGIN/COMMIT round trips.
  template <class F>
  auto read(F&& f) -> decltype(f(std::declval<pqxx::transaction_base&>())) {
    return run<pqxx::nontransaction>(std::forward<F>(f));
  }

  void migrate() {
    write([&](pqxx::transaction_base& tx) {
      exec(tx, "SELECT pg_advisory_xact_lock($1)", Params()(kMigrateLock));
      tx.exec("CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, name TEXT NOT NULL, "
              "applied_at TEXT NOT NULL)");
      const int current = integer(tx.exec("SELECT COALESCE(MAX(version), 0) FROM schema_migrations")[0][0]);
      if (current > schema_version()) {
        throw StoreError(redacted(url_) + ": schema version " + std::to_string(current) +
                         " is newer than this tava knows (" + std::to_string(schema_version()) + "); use a newer tava");
      }
      for (const auto& m : detail::postgres_migrations()) {
        const int version = std::atoi(m.name.c_str());
        if (version <= current) continue;
        try {
          tx.exec(m.sql);
        } catch (const pqxx::sql_error& e) {
          throw StoreError(redacted(url_) + ": migration postgres/" + m.name + " failed (" + trim(e.what()) + ")");
        }
        exec(tx, std::string("INSERT INTO schema_migrations (version, name, applied_at) VALUES ($1, $2, ") + kNow + ")",
             Params()(version)(m.name));
      }
      return true;
    });
  }

  void set_progress(pqxx::transaction_base& tx, const std::string& participant, const Progress& next) {
    exec(tx, std::string("UPDATE participants SET step = $1, mission = $2, site = $3, updated_at = ") + kNow +
                 " WHERE id = $4",
         Params()(next.step)(next.mission)(next.site)(participant));
  }

  // SQLite's INSERT OR REPLACE: a replaced item moves to the end of the order (a new seq), as its rowid would.
  void insert_items(pqxx::transaction_base& tx, const std::vector<QuestionnaireItem>& items) {
    for (const auto& item : items) {
      exec(tx,
           "INSERT INTO questionnaire_items (participant, mission, instrument, item, response) VALUES ($1, $2, $3, "
           "$4, $5) ON CONFLICT (participant, mission, instrument, item) DO UPDATE SET response = EXCLUDED.response, "
           "seq = EXCLUDED.seq",
           Params()(item.participant)(item.mission)(item.instrument)(item.item)(item.response));
    }
  }

  static std::string credential_select() {
    return "SELECT c.id, c.kind, c.study, c.hash, c.origin, c.label, c.max_agents, c.max_sites, c.created_at, "
           "c.revoked_at, (SELECT COUNT(*) FROM agents a WHERE a.credential = c.id) + (SELECT COUNT(*) FROM "
           "participants p WHERE p.credential = c.id) FROM credentials c";
  }
  static CredentialRecord read_credential(const pqxx::row& q) {
    CredentialRecord c;
    c.id = text(q[0]), c.kind = text(q[1]), c.study = text(q[2]), c.hash = text(q[3]), c.origin = text(q[4]);
    c.label = text(q[5]);
    c.max_agents = optional_integer(q[6]), c.max_sites = optional_integer(q[7]);
    c.created_at = text(q[8]);
    if (!q[9].is_null()) c.revoked_at = text(q[9]);
    c.uses = int64(q[10]);
    return c;
  }
  static std::string participant_columns() {
    return "id, study, token, recruitment_key, recruitment, pilot, excluded, latin_row, step, mission, site, "
           "created_at, updated_at, seq";
  }
  static std::string participant_select() { return "SELECT " + participant_columns() + " FROM participants"; }
  static ParticipantRecord read_participant(const pqxx::row& q) {
    ParticipantRecord p;
    p.id = text(q[0]), p.study = text(q[1]), p.token = text(q[2]);
    if (!q[3].is_null()) p.recruitment_key = text(q[3]);
    p.recruitment = text(q[4]);
    p.pilot = integer(q[5]) != 0, p.excluded = integer(q[6]) != 0;
    p.latin_row = integer(q[7]);
    p.progress = {text(q[8]), integer(q[9]), integer(q[10])};
    p.created_at = text(q[11]), p.updated_at = text(q[12]);
    p.seq = int64(q[13]);
    return p;
  }
  std::optional<ParticipantRecord> one_participant(const std::string& where, const std::string& value) {
    return read([&](pqxx::transaction_base& tx) -> std::optional<ParticipantRecord> {
      const auto r = exec(tx, participant_select() + where, Params()(value));
      if (r.empty()) return std::nullopt;
      return read_participant(r[0]);
    });
  }

  static std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
  }

  std::string url_;
  std::mutex pool_mutex_;
  std::condition_variable pool_cv_;
  std::vector<std::unique_ptr<Conn>> idle_;
  int open_ = 0;  // connections leased or idle
  static thread_local Conn* current_;  // the connection leased by the call running on this thread
};

thread_local PostgresStore::Conn* PostgresStore::current_ = nullptr;

}  // namespace

std::unique_ptr<TrialStore> open_postgres_store(const std::string& url) {
  return std::make_unique<PostgresStore>(url);
}

}  // namespace tava::store

// SQLite implementation of TrialStore: one connection, serialized by the store's own mutex (so it is opened
// SQLITE_OPEN_NOMUTEX: no second lock inside SQLite); prepared statements only (the migrations, fixed DDL text
// from sql/, are the one use of sqlite3_exec).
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
#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <map>
#include <mutex>

#include "migrations.hpp"
#include "tava/store/trial_store.hpp"

namespace tava::store {

namespace {

constexpr const char* kNow = "strftime('%Y-%m-%dT%H:%M:%fZ','now')";

class Statement {
 public:
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  Statement& bind(int i, const std::string& v) {
    check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Statement& bind(int i, const char* v) { return bind(i, std::string(v)); }
  Statement& bind(int i, int v) {
    check(sqlite3_bind_int(stmt_, i, v));
    return *this;
  }
  Statement& bind(int i, std::int64_t v) {
    check(sqlite3_bind_int64(stmt_, i, v));
    return *this;
  }
  Statement& bind(int i, double v) {
    check(sqlite3_bind_double(stmt_, i, v));
    return *this;
  }
  Statement& bind(int i, bool v) { return bind(i, v ? 1 : 0); }
  template <class T>
  Statement& bind(int i, const std::optional<T>& v) {
    if (v) return bind(i, *v);
    check(sqlite3_bind_null(stmt_, i));
    return *this;
  }
  // True while there is a row.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw StoreError(std::string("database: ") + sqlite3_errmsg(db_));
  }
  // Runs to completion; returns the number of changed rows.
  int run() {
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
  void check(int rc) const {
    if (rc != SQLITE_OK) throw StoreError(std::string("database: bind failed: ") + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_;
};

class SqliteStore final : public TrialStore {
 public:
  explicit SqliteStore(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                        nullptr) != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw StoreError(path + ": cannot open the database (" + why + ")");
    }
    try {
      // A writer of another connection (a locked database) is waited for this long, then the call fails
      // with StoreError (503: not stored).
      sqlite3_busy_timeout(db_, 2000);
      pragma("PRAGMA journal_mode=WAL", "wal");
      pragma("PRAGMA synchronous=FULL", nullptr);
      pragma("PRAGMA foreign_keys=ON", nullptr);
      migrate(path);
      // Group commit (see the top of the file): from here on commits are synced by wait_durable().
      wal_fd_ = ::open((path + "-wal").c_str(), O_RDWR | O_CLOEXEC);
      if (wal_fd_ >= 0) pragma("PRAGMA synchronous=NORMAL", nullptr);
    } catch (...) {
      close();
      throw;
    }
  }
  ~SqliteStore() override { close(); }
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  void register_study(const std::string& id, const std::string& definition) override {
    Call call(*this);
    Tx tx(*this);
    {
      auto q = prepare("SELECT definition FROM studies WHERE id = ?");
      q.bind(1, id);
      if (q.step()) {
        if (q.text(0) != definition) {
          throw InvalidInput("study '" + id +
                             "': the database holds participants of another definition of this study; give the "
                             "changed study a new name, or use another --db");
        }
        return;
      }
    }
    prepare(std::string("INSERT INTO studies (id, definition, created_at) VALUES (?, ?, ") + kNow + ")")
        .bind(1, id)
        .bind(2, definition)
        .run();
    tx.commit();
  }

  EnrollResult enroll(const NewParticipant& p, int rows,
                      const std::function<int(const std::vector<int>&)>& choose_row) override {
    Call call(*this);
    Tx tx(*this);
    if (p.recruitment_key) {
      auto q = prepare(participant_select() + " WHERE study = ? AND recruitment_key = ?");
      q.bind(1, p.study).bind(2, *p.recruitment_key);
      if (q.step()) return {read_participant(q), false};
    }
    std::vector<int> counts(static_cast<std::size_t>(rows), 0);
    {
      auto q = prepare(
          "SELECT latin_row, step, COUNT(*) FROM participants WHERE study = ? AND pilot = ? AND excluded = 0 "
          "GROUP BY latin_row, step");
      q.bind(1, p.study).bind(2, p.pilot);
      while (q.step()) {
        const int row = q.integer(0);
        if (row >= 0 && row < rows && !is_free_step(p, q.text(1))) counts[static_cast<std::size_t>(row)] += q.integer(2);
      }
    }
    const int row = choose_row(counts);
    std::int64_t seq = 1;
    {
      auto q = prepare("SELECT COALESCE(MAX(seq), 0) + 1 FROM participants");
      if (q.step()) seq = q.int64(0);
    }
    char id[32];
    std::snprintf(id, sizeof id, "p%05lld", static_cast<long long>(seq));
    prepare(std::string("INSERT INTO participants (seq, id, study, token, recruitment_key, recruitment, pilot, "
                        "latin_row, step, mission, site, credential, created_at, updated_at) VALUES (?, ?, ?, ?, ?, "
                        "?, ?, ?, ?, ?, ?, ?, ") +
            kNow + ", " + kNow + ")")
        .bind(1, seq)
        .bind(2, std::string(id))
        .bind(3, p.study)
        .bind(4, p.token)
        .bind(5, p.recruitment_key)
        .bind(6, p.recruitment)
        .bind(7, p.pilot)
        .bind(8, row)
        .bind(9, p.progress.step)
        .bind(10, p.progress.mission)
        .bind(11, p.progress.site)
        .bind(12, p.credential)
        .run();
    EnrollResult result;
    {
      auto q = prepare(participant_select() + " WHERE id = ?");
      q.bind(1, std::string(id));
      q.step();
      result = {read_participant(q), true};
    }
    tx.commit();
    return result;
  }

  std::optional<ParticipantRecord> participant_by_token(const std::string& token) override {
    return one_participant(" WHERE token = ?", token);
  }
  std::optional<ParticipantRecord> participant(const std::string& id) override {
    return one_participant(" WHERE id = ?", id);
  }
  std::vector<ParticipantRecord> participants(const std::string& study, std::int64_t after_seq) override {
    Call call(*this);
    // "+study": not through the (study, pilot, latin_row) index, so `seq > ?` is a range of the primary key
    // (only the new participants are visited, not every one of the study).
    auto q = prepare(participant_select() + " WHERE +study = ? AND seq > ? ORDER BY seq");
    q.bind(1, study).bind(2, after_seq);
    std::vector<ParticipantRecord> out;
    while (q.step()) out.push_back(read_participant(q));
    return out;
  }
  bool set_excluded(const std::string& id, bool excluded) override {
    Call call(*this);
    Tx tx(*this);
    const int n = prepare(std::string("UPDATE participants SET excluded = ?, updated_at = ") + kNow + " WHERE id = ?")
                      .bind(1, excluded)
                      .bind(2, id)
                      .run();
    tx.commit();
    return n > 0;
  }

  bool put_answer(const std::string& participant, const std::string& kind, const std::string& payload,
                  const std::vector<QuestionnaireItem>& items, const Progress& next) override {
    Call call(*this);
    Tx tx(*this);
    const int n = prepare(std::string("INSERT OR IGNORE INTO answers (participant, kind, payload, created_at) "
                                      "VALUES (?, ?, ?, ") +
                          kNow + ")")
                      .bind(1, participant)
                      .bind(2, kind)
                      .bind(3, payload)
                      .run();
    if (n == 0) return false;
    insert_items(items);
    set_progress(participant, next);
    tx.commit();
    return true;
  }
  std::optional<std::string> answer(const std::string& participant, const std::string& kind) override {
    Call call(*this);
    auto q = prepare("SELECT payload FROM answers WHERE participant = ? AND kind = ?");
    q.bind(1, participant).bind(2, kind);
    if (!q.step()) return std::nullopt;
    return q.text(0);
  }

  bool start_mission(const MissionRecord& m, const std::vector<QuestionnaireItem>& items,
                     const Progress& next) override {
    Call call(*this);
    Tx tx(*this);
    const int n =
        prepare(std::string("INSERT OR IGNORE INTO missions (participant, position, strategy, layout_seed, "
                            "preference_health, initial_trust, measures, started_at) VALUES (?, ?, ?, ?, ?, ?, NULL, ") +
                kNow + ")")
            .bind(1, m.participant)
            .bind(2, m.position)
            .bind(3, m.strategy)
            .bind(4, static_cast<std::int64_t>(m.layout_seed))
            .bind(5, m.preference_health)
            .bind(6, m.initial_trust)
            .run();
    if (n == 0) return false;
    insert_items(items);
    set_progress(m.participant, next);
    tx.commit();
    return true;
  }
  std::vector<MissionRecord> missions(const std::string& participant) override {
    Call call(*this);
    return read_missions(participant);
  }
  std::vector<MissionRecord> read_missions(const std::string& participant) {
    auto q = prepare(
        "SELECT participant, position, strategy, layout_seed, preference_health, initial_trust, measures "
        "FROM missions WHERE participant = ? ORDER BY position");
    q.bind(1, participant);
    std::vector<MissionRecord> out;
    while (q.step()) {
      out.push_back({q.text(0), q.integer(1), q.text(2), static_cast<std::uint64_t>(q.int64(3)), q.real(4),
                     q.real(5), q.text(6)});
    }
    return out;
  }

  bool put_choice(const TrialRecord& t, const Progress& next) override {
    Call call(*this);
    Tx tx(*this);
    const int n = prepare(std::string("INSERT OR IGNORE INTO trials (participant, mission, site, after_scan, "
                                      "recommendation, action, threat, decision_ms, chosen_at) VALUES (?, ?, ?, ?, "
                                      "?, ?, ?, ?, ") +
                          kNow + ")")
                      .bind(1, t.participant)
                      .bind(2, t.mission)
                      .bind(3, t.site)
                      .bind(4, t.after_scan)
                      .bind(5, t.recommendation)
                      .bind(6, t.action)
                      .bind(7, t.threat)
                      .bind(8, t.decision_ms)
                      .run();
    if (n == 0) return false;
    set_progress(t.participant, next);
    tx.commit();
    return true;
  }
  bool put_trust_report(const std::string& participant, int mission, int site, double trust_report,
                        const std::string& record, const std::optional<std::string>& mission_measures,
                        const Progress& next) override {
    Call call(*this);
    Tx tx(*this);
    const int n = prepare(std::string("UPDATE trials SET trust_report = ?, record = ?, reported_at = ") + kNow +
                          " WHERE participant = ? AND mission = ? AND site = ? AND trust_report IS NULL")
                      .bind(1, trust_report)
                      .bind(2, record)
                      .bind(3, participant)
                      .bind(4, mission)
                      .bind(5, site)
                      .run();
    if (n == 0) return false;
    if (mission_measures) set_mission_measures(participant, mission, *mission_measures);
    set_progress(participant, next);
    tx.commit();
    return true;
  }
  std::vector<TrialRecord> trials(const std::string& participant) override {
    Call call(*this);
    return read_trials(participant);
  }
  std::optional<ParticipantSnapshot> snapshot(const std::string& id) override {
    Call call(*this);
    // One read transaction for the three SELECTs: `q` stays stepped (not reset) until the end of this
    // function, which holds SQLite's read snapshot open across the other two (no commit of another connection
    // lands in between); this connection itself writes nothing meanwhile (the store's mutex).
    auto q = prepare(participant_select() + " WHERE id = ?");
    q.bind(1, id);
    if (!q.step()) return std::nullopt;
    ParticipantSnapshot out{read_participant(q), read_missions(id), read_trials(id, false)};
    return out;
  }
  std::vector<TrialRecord> read_trials(const std::string& participant, bool with_record = true) {
    auto q = prepare(std::string("SELECT participant, mission, site, after_scan, recommendation, action, threat, "
                                 "decision_ms, trust_report, ") +
                     (with_record ? "record" : "''") + " FROM trials WHERE participant = ? ORDER BY mission, site");
    q.bind(1, participant);
    std::vector<TrialRecord> out;
    while (q.step()) {
      out.push_back({q.text(0), q.integer(1), q.integer(2), q.real(3), q.integer(4), q.integer(5), q.integer(6),
                     q.optional_real(7), q.optional_real(8), q.text(9)});
    }
    return out;
  }

  bool put_questionnaire(const std::string& participant, const std::string& kind, int mission,
                         const std::vector<QuestionnaireItem>& items, const std::string& mission_measures,
                         const Progress& next) override {
    Call call(*this);
    Tx tx(*this);
    const int n = prepare(std::string("INSERT OR IGNORE INTO answers (participant, kind, payload, created_at) "
                                      "VALUES (?, ?, '{}', ") +
                          kNow + ")")
                      .bind(1, participant)
                      .bind(2, kind)
                      .run();
    if (n == 0) return false;
    insert_items(items);
    set_mission_measures(participant, mission, mission_measures);
    set_progress(participant, next);
    tx.commit();
    return true;
  }
  std::vector<QuestionnaireItem> questionnaire_items(const std::string& participant) override {
    Call call(*this);
    auto q = prepare(
        "SELECT participant, mission, instrument, item, response FROM questionnaire_items WHERE participant = ? "
        "ORDER BY mission, rowid");
    q.bind(1, participant);
    std::vector<QuestionnaireItem> out;
    while (q.step()) out.push_back({q.text(0), q.integer(1), q.text(2), q.text(3), q.text(4)});
    return out;
  }

  AgentCreation create_agent(const AgentRecord& a, int max_agents) override {
    Call call(*this);
    Tx tx(*this);  // BEGIN IMMEDIATE: the check and the insert are one step for every connection
    if (a.credential) {
      auto c = prepare("SELECT revoked_at IS NOT NULL, (SELECT COUNT(*) FROM agents WHERE credential = ?1) FROM "
                       "credentials WHERE id = ?1");
      c.bind(1, *a.credential);
      if (!c.step() || c.integer(0) != 0) return AgentCreation::revoked;
      if (c.int64(1) >= max_agents) return AgentCreation::at_cap;
    }
    prepare(std::string("INSERT INTO agents (id, token, study, participant, strategy, initial_trust, config, "
                        "credential, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ") +
            kNow + ")")
        .bind(1, a.id)
        .bind(2, a.token)
        .bind(3, a.study)
        .bind(4, a.participant)
        .bind(5, a.strategy)
        .bind(6, a.initial_trust)
        .bind(7, a.config)
        .bind(8, a.credential)
        .run();
    tx.commit();
    return AgentCreation::created;
  }
  std::optional<AgentRecord> agent(const std::string& id) override {
    Call call(*this);
    auto q = prepare(
        "SELECT id, token, study, participant, strategy, initial_trust, config, credential FROM agents WHERE id = ?");
    q.bind(1, id);
    if (!q.step()) return std::nullopt;
    AgentRecord a{q.text(0), q.text(1), q.text(2), q.text(3), q.text(4), q.real(5), q.text(6), std::nullopt};
    if (!q.null(7)) a.credential = q.text(7);
    return a;
  }
  bool put_agent_scan(const std::string& agent, int site, double after_scan) override {
    Call call(*this);
    Tx tx(*this);
    const int n = prepare("INSERT OR IGNORE INTO agent_sites (agent, site, after_scan) VALUES (?, ?, ?)")
                      .bind(1, agent)
                      .bind(2, site)
                      .bind(3, after_scan)
                      .run();
    tx.commit();
    return n > 0;
  }
  bool put_agent_outcome(const std::string& agent, int site, int action, int threat, double trust_report,
                         const std::string& record) override {
    Call call(*this);
    Tx tx(*this);
    const int n = prepare(
                      "UPDATE agent_sites SET action = ?, threat = ?, trust_report = ?, record = ? WHERE agent = ? "
                      "AND site = ? AND record IS NULL")
                      .bind(1, action)
                      .bind(2, threat)
                      .bind(3, trust_report)
                      .bind(4, record)
                      .bind(5, agent)
                      .bind(6, site)
                      .run();
    tx.commit();
    return n > 0;
  }
  std::vector<AgentSiteRecord> agent_sites(const std::string& agent) override {
    Call call(*this);
    auto q = prepare(
        "SELECT agent, site, after_scan, action, threat, trust_report, record FROM agent_sites WHERE agent = ? "
        "ORDER BY site");
    q.bind(1, agent);
    std::vector<AgentSiteRecord> out;
    while (q.step()) {
      out.push_back({q.text(0), q.integer(1), q.real(2), q.optional_integer(3), q.optional_integer(4),
                     q.optional_real(5), q.text(6)});
    }
    return out;
  }

  std::vector<TrialTimes> trial_times(const std::string& study) override {
    Call call(*this);
    auto q = prepare(
        "SELECT t.participant, t.mission, t.site, t.chosen_at, t.reported_at FROM participants p JOIN trials t ON "
        "t.participant = p.id WHERE p.study = ? ORDER BY t.participant, t.mission, t.site");
    q.bind(1, study);
    std::vector<TrialTimes> out;
    while (q.step()) {
      TrialTimes t{q.text(0), q.integer(1), q.integer(2), q.text(3), std::nullopt};
      if (!q.null(4)) t.reported_at = q.text(4);
      out.push_back(std::move(t));
    }
    return out;
  }
  std::map<std::string, std::string> answer_times(const std::string& study, const std::string& kind) override {
    Call call(*this);
    auto q = prepare(
        "SELECT a.participant, a.created_at FROM participants p JOIN answers a ON a.participant = p.id WHERE "
        "p.study = ? AND a.kind = ?");
    q.bind(1, study).bind(2, kind);
    std::map<std::string, std::string> out;
    while (q.step()) out[q.text(0)] = q.text(1);
    return out;
  }

  CredentialRecord put_credential(const CredentialRecord& c) override {
    Call call(*this);
    Tx tx(*this);
    prepare(std::string("INSERT INTO credentials (id, kind, study, hash, origin, label, max_agents, max_sites, "
                        "created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ") +
            kNow + ") ON CONFLICT (study, hash) DO UPDATE SET label = excluded.label, max_agents = "
                   "excluded.max_agents, max_sites = excluded.max_sites")
        .bind(1, c.id)
        .bind(2, c.kind)
        .bind(3, c.study)
        .bind(4, c.hash)
        .bind(5, c.origin)
        .bind(6, c.label)
        .bind(7, c.max_agents)
        .bind(8, c.max_sites)
        .run();
    auto q = prepare(credential_select() + " WHERE c.study = ? AND c.hash = ?");
    q.bind(1, c.study).bind(2, c.hash);
    if (!q.step()) throw StoreError("database: the credential just stored cannot be read back");
    CredentialRecord out = read_credential(q);
    q.run();
    tx.commit();
    return out;
  }
  std::vector<CredentialRecord> credentials(const std::string& study, const std::string& kind) override {
    Call call(*this);
    auto q = prepare(credential_select() + " WHERE c.study = ? AND c.kind = ? ORDER BY c.created_at, c.id");
    q.bind(1, study).bind(2, kind);
    std::vector<CredentialRecord> out;
    while (q.step()) out.push_back(read_credential(q));
    return out;
  }
  bool revoke_credential(const std::string& study, const std::string& id) override {
    Call call(*this);
    Tx tx(*this);
    const int known = prepare(std::string("UPDATE credentials SET revoked_at = COALESCE(revoked_at, ") + kNow +
                              ") WHERE study = ? AND id = ?")
                          .bind(1, study)
                          .bind(2, id)
                          .run();
    tx.commit();
    return known > 0;
  }

 private:
  // BEGIN IMMEDIATE … COMMIT; rolls back unless committed.
  class Tx {
   public:
    explicit Tx(SqliteStore& s) : s_(s) { s_.prepare("BEGIN IMMEDIATE").run(); }
    Tx(const Tx&) = delete;
    Tx& operator=(const Tx&) = delete;
    void commit() {
      s_.prepare("COMMIT").run();
      done_ = true;
      ++s_.committed_;
    }
    ~Tx() {
      if (!done_) sqlite3_exec(s_.db_, "ROLLBACK", nullptr, nullptr, nullptr);
    }

   private:
    SqliteStore& s_;
    bool done_ = false;
  };

  Statement prepare(const std::string& sql) {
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

  void pragma(const std::string& sql, const char* expect) {
    auto q = prepare(sql);
    if (!q.step()) return;
    if (expect != nullptr && q.text(0) != expect) {
      throw StoreError("database: " + sql + " gave '" + q.text(0) + "', expected '" + expect + "'");
    }
    while (q.step()) {
    }
  }

  void migrate(const std::string& path) {
    prepare("CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, name TEXT NOT NULL, "
            "applied_at TEXT NOT NULL)")
        .run();
    int current = 0;
    {
      auto q = prepare("SELECT COALESCE(MAX(version), 0) FROM schema_migrations");
      if (q.step()) current = q.integer(0);
    }
    if (current > schema_version()) {
      throw StoreError(path + ": schema version " + std::to_string(current) + " is newer than this tava knows (" +
                       std::to_string(schema_version()) + "); use a newer tava");
    }
    for (const auto& m : detail::migrations()) {
      const int version = std::atoi(m.name.c_str());
      if (version <= current) continue;
      Tx tx(*this);
      char* error = nullptr;
      if (sqlite3_exec(db_, m.sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
        const std::string why = error ? error : "unknown error";
        sqlite3_free(error);
        throw StoreError(path + ": migration " + m.name + " failed (" + why + ")");
      }
      prepare(std::string("INSERT INTO schema_migrations (version, name, applied_at) VALUES (?, ?, ") + kNow + ")")
          .bind(1, version)
          .bind(2, m.name)
          .run();
      tx.commit();
    }
  }

  void set_mission_measures(const std::string& participant, int mission, const std::string& measures) {
    prepare("UPDATE missions SET measures = ? WHERE participant = ? AND position = ?")
        .bind(1, measures)
        .bind(2, participant)
        .bind(3, mission)
        .run();
  }
  void set_progress(const std::string& participant, const Progress& next) {
    prepare(std::string("UPDATE participants SET step = ?, mission = ?, site = ?, updated_at = ") + kNow +
            " WHERE id = ?")
        .bind(1, next.step)
        .bind(2, next.mission)
        .bind(3, next.site)
        .bind(4, participant)
        .run();
  }

  void insert_items(const std::vector<QuestionnaireItem>& items) {
    for (const auto& item : items) {
      prepare("INSERT OR REPLACE INTO questionnaire_items (participant, mission, instrument, item, response) "
              "VALUES (?, ?, ?, ?, ?)")
          .bind(1, item.participant)
          .bind(2, item.mission)
          .bind(3, item.instrument)
          .bind(4, item.item)
          .bind(5, item.response)
          .run();
    }
  }

  static std::string credential_select() {
    return "SELECT c.id, c.kind, c.study, c.hash, c.origin, c.label, c.max_agents, c.max_sites, c.created_at, "
           "c.revoked_at, (SELECT COUNT(*) FROM agents a WHERE a.credential = c.id) + (SELECT COUNT(*) FROM "
           "participants p WHERE p.credential = c.id) FROM credentials c";
  }
  static CredentialRecord read_credential(const Statement& q) {
    CredentialRecord c;
    c.id = q.text(0), c.kind = q.text(1), c.study = q.text(2), c.hash = q.text(3), c.origin = q.text(4);
    c.label = q.text(5);
    c.max_agents = q.optional_integer(6), c.max_sites = q.optional_integer(7);
    c.created_at = q.text(8);
    if (!q.null(9)) c.revoked_at = q.text(9);
    c.uses = q.int64(10);
    return c;
  }
  static std::string participant_select() {
    return "SELECT id, study, token, recruitment_key, recruitment, pilot, excluded, latin_row, step, mission, site, "
           "created_at, updated_at, seq FROM participants";
  }
  static ParticipantRecord read_participant(const Statement& q) {
    ParticipantRecord p;
    p.id = q.text(0), p.study = q.text(1), p.token = q.text(2);
    if (!q.null(3)) p.recruitment_key = q.text(3);
    p.recruitment = q.text(4);
    p.pilot = q.integer(5) != 0, p.excluded = q.integer(6) != 0;
    p.latin_row = q.integer(7);
    p.progress = {q.text(8), q.integer(9), q.integer(10)};
    p.created_at = q.text(11), p.updated_at = q.text(12);
    p.seq = q.int64(13);
    return p;
  }
  std::optional<ParticipantRecord> one_participant(const std::string& where, const std::string& value) {
    Call call(*this);
    auto q = prepare(participant_select() + where);
    q.bind(1, value);
    if (!q.step()) return std::nullopt;
    return read_participant(q);
  }

  // Holds the connection for one call; when the call is done (and did not throw), releases it and waits
  // until everything committed so far, the call's own writes and whatever it read, is on disk. A failure to
  // sync is thrown from here (hence noexcept(false)): the call then fails as a whole.
  class Call {
   public:
    explicit Call(SqliteStore& s) : s_(s), lock_(s.mutex_), exceptions_(std::uncaught_exceptions()) {}
    Call(const Call&) = delete;
    Call& operator=(const Call&) = delete;
    ~Call() noexcept(false) {
      const std::uint64_t target = s_.committed_;
      lock_.unlock();
      if (std::uncaught_exceptions() == exceptions_) s_.wait_durable(target);
    }

   private:
    SqliteStore& s_;
    std::unique_lock<std::mutex> lock_;
    int exceptions_;
  };

  void wait_durable(std::uint64_t target) {
    if (wal_fd_ < 0) return;  // synchronous=FULL: every commit was synced by SQLite
    std::unique_lock lock(sync_mutex_);
    while (durable_ < target) {
      if (sync_failed_) throw StoreError("database: an earlier fsync of the write-ahead log failed; restart the server");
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
      if (rc != 0) sync_failed_ = true;
      else durable_ = std::max(durable_, upto);
      sync_cv_.notify_all();
      if (rc != 0) throw StoreError(std::string("database: cannot sync the write-ahead log (") + std::strerror(error) + ")");
    }
  }

  void close() {
    for (auto& [sql, stmt] : cache_) sqlite3_finalize(stmt);
    cache_.clear();
    if (db_ != nullptr) sqlite3_close(db_);
    db_ = nullptr;
    if (wal_fd_ >= 0) ::close(wal_fd_);  // after sqlite3_close: no lock of SQLite's is on this file
    wal_fd_ = -1;
  }

  sqlite3* db_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, sqlite3_stmt*> cache_;
  // Group commit: commits counted under mutex_; durable_ = the count covered by the last fdatasync.
  int wal_fd_ = -1;
  std::atomic<std::uint64_t> committed_{0};
  std::mutex sync_mutex_;
  std::condition_variable sync_cv_;
  std::uint64_t durable_ = 0;
  bool syncing_ = false, sync_failed_ = false;
};

}  // namespace

std::unique_ptr<TrialStore> open_sqlite_store(const std::string& path) { return std::make_unique<SqliteStore>(path); }

int schema_version() {
  int version = 0;
  for (const auto& m : detail::migrations()) version = std::max(version, std::atoi(m.name.c_str()));
  return version;
}

}  // namespace tava::store

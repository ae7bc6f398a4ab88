// The TrialStore contract written once, over a small seam to the database (SqlStore<Backend>): the SQL, the
// control flow of every call, the row mappers, the enrolment algorithm and the migrations. sqlite_store.cpp
// and postgres_store.cpp each give a Backend and instantiate SqlStore once.
//
// A Backend provides:
//   static constexpr Dialect dialect;            the SQL that differs (below)
//   using Connection = …;                        one call's connection (and transaction), passed explicitly
//     Statement Connection::prepare(const std::string& sql);   `?` placeholders; prepared once per connection
//     void Connection::exec_script(const std::string& sql);    several statements (a migration); StoreError
//   Statement: bind(v) (in placeholder order; std::optional: NULL when empty), bool step() (true while a row),
//     std::int64_t run() (to the end: the rows changed), and of the current row null/text/integer/int64/real(c)
//   write(f):    f(Connection&) in one transaction, committed durably before write returns
//   read(f):     f(Connection&) for reads, each statement on committed data
//   snapshot(f): f(Connection&) in one consistent read (every statement sees the same commits)
//   lock_enrollment(Connection&), lock_migrations(Connection&): within write(): enrolments (migrations) of
//     every connection and process run one after another until the commit
//   opened(): called once the migrations are applied (read-write)
//   readonly(): opened read-only (open_store(db, Access::read_only)): no migrations
//   where(): the file or the redacted URL, for messages
// Statements that fail throw StoreError; tava errors thrown by f (InvalidInput) pass through write/read.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

#include "migrations.hpp"
#include "tava/store/trial_store.hpp"

namespace tava::store::detail {

// What the two SQL dialects spell differently.
struct Dialect {
  const char* now;               // the current time as the stores' UTC text with milliseconds
  const char* insert_once;       // "INSERT …" of a row that is never overwritten: a repeat changes no row …
  const char* insert_once_end;   // … and what ends that statement
  const char* item_upsert;       // a questionnaire item (participant, mission, instrument, item, response, position): a
                                 // repeated item replaces the stored one and moves to the end of the order
  const char* item_order;        // the column of that order
  const char* study_scan;        // `study` in `WHERE <study_scan> = ? AND seq > ?` (SQLite: not through the
                                 // (study, pilot, latin_row) index, so seq is a range of the primary key)
  const char* for_update;        // appended to the SELECT of a credential whose agents are counted next
  const char* migration_folder;  // where the dialect's migrations are, for messages ("" or "postgres/")
  const char* detail_bytes;      // the bytes (not characters) of events.detail
};

inline int migration_version(const Migration& m) {
  return std::atoi(m.name.c_str());
}

inline int last_version(const std::vector<Migration>& all) {
  int version = 0;
  for (const auto& m : all) version = std::max(version, migration_version(m));
  return version;
}

template <class Backend>
class SqlStore final : public TrialStore {
  using Connection = typename Backend::Connection;
  static constexpr const Dialect& d = Backend::dialect;

 public:
  // Opens through `Backend(args…)`; read-write: applies the migrations of `all` the database has not seen;
  // read-only: the database must be at the version of `all`.
  template <class... Args>
  explicit SqlStore(const std::vector<Migration>& all, Args&&... args) : db_(std::forward<Args>(args)...) {
    if (db_.readonly()) {
      require_version(last_version(all));
    } else {
      migrate(all);
      db_.opened();
    }
  }

  StoredStudy register_study(const std::string& id, const std::string& definition, const std::string& origin,
                             const std::string& state) override {
    return db_.write([&](Connection& c) {
      // Two servers starting at once: the second INSERT changes nothing, then both compare with the stored one.
      static const std::string insert = std::string(d.insert_once) +
                                        " studies (id, definition, created_at, state, origin) VALUES (?, ?, " + d.now +
                                        ", ?, ?)" + d.insert_once_end;
      if (c.prepare(insert).bind(id).bind(definition).bind(state).bind(origin).run() > 0) {
        static const std::string first = std::string(
                                             "INSERT INTO study_versions (study, version, definition, "
                                             "created_at) VALUES (?, 1, ?, ") +
                                         d.now + ")";
        c.prepare(first).bind(id).bind(definition).run();
      }
      StoredStudy s = read_study(c, id);
      if (s.definition != definition) {
        static const std::string next = std::string(
                                            "INSERT INTO study_versions (study, version, definition, "
                                            "created_at) VALUES (?, ?, ?, ") +
                                        d.now + ")";
        c.prepare(next).bind(id).bind(s.version + 1).bind(definition).run();
        s.version += 1, s.definition = definition;
      }
      return s;
    });
  }

  std::vector<StudyVersion> study_versions(const std::string& id) override {
    return db_.read([&](Connection& c) {
      auto q = c.prepare("SELECT version, definition, created_at FROM study_versions WHERE study = ? ORDER BY version");
      q.bind(id);
      std::vector<StudyVersion> out;
      while (q.step()) out.push_back({q.integer(0), q.text(1), q.text(2)});
      return out;
    });
  }

  std::vector<StoredStudy> studies() override {
    return db_.read([&](Connection& c) {
      std::vector<std::string> ids;
      auto q = c.prepare("SELECT id FROM studies ORDER BY id");
      while (q.step()) ids.push_back(q.text(0));
      std::vector<StoredStudy> out;
      for (const auto& id : ids) out.push_back(read_study(c, id));
      return out;
    });
  }

  bool set_study_state(const std::string& id, const std::string& state) override {
    return db_.write([&](Connection& c) {
      return c.prepare("UPDATE studies SET state = ? WHERE id = ?").bind(state).bind(id).run() > 0;
    });
  }

  EnrollResult enroll(const NewParticipant& p, int rows,
                      const std::function<int(const std::vector<int>&)>& choose_row) override {
    return db_.write([&](Connection& c) -> EnrollResult {
      db_.lock_enrollment(c);
      if (p.recruitment_key) {
        static const std::string by_key = participant_select() + " WHERE study = ? AND recruitment_key = ?";
        auto q = c.prepare(by_key);
        q.bind(p.study).bind(*p.recruitment_key);
        if (q.step()) return {read_participant(q), false};
      }
      if (p.time_out) time_out_in(c, p.study, *p.time_out, "");
      std::vector<int> counts(static_cast<std::size_t>(rows), 0);
      {
        auto q = c.prepare(
            "SELECT latin_row, step, COUNT(*) FROM participants WHERE study = ? AND pilot = ? AND excluded = 0 "
            "AND timed_out_ms IS NULL GROUP BY latin_row, step");
        q.bind(p.study).bind(p.pilot);
        while (q.step()) {
          const int row = q.integer(0);
          if (row >= 0 && row < rows && !is_free_step(p, q.text(1)))
            counts[static_cast<std::size_t>(row)] += q.integer(2);
        }
      }
      const int row = choose_row(counts);
      std::int64_t seq = 1;
      {
        auto q = c.prepare("SELECT COALESCE(MAX(seq), 0) + 1 FROM participants");
        if (q.step()) seq = q.int64(0);
      }
      char id[32];
      std::snprintf(id, sizeof id, "p%05lld", static_cast<long long>(seq));
      static const std::string insert =
          std::string(
              "INSERT INTO participants (seq, id, study, token, recruitment_key, recruitment, pilot, "
              "latin_row, step, mission, site, credential, study_version, source, active_ms, created_at, updated_at) "
              "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ") +
          d.now + ", " + d.now + ") RETURNING " + participant_columns();
      auto q = c.prepare(insert);
      q.bind(seq)
          .bind(std::string(id))
          .bind(p.study)
          .bind(p.token)
          .bind(p.recruitment_key)
          .bind(p.recruitment)
          .bind(p.pilot)
          .bind(row)
          .bind(p.progress.step)
          .bind(p.progress.mission)
          .bind(p.progress.site)
          .bind(p.credential)
          .bind(p.study_version)
          .bind(p.source)
          .bind(p.active_ms);
      if (!q.step()) throw StoreError("database: the participant just enrolled cannot be read back");
      return {read_participant(q), true};
    });
  }

  std::optional<ParticipantRecord> participant_by_token(const std::string& token) override {
    static const std::string sql = participant_select() + " WHERE token = ?";
    return one_participant(sql, token);
  }
  std::optional<ParticipantRecord> participant(const std::string& id) override {
    static const std::string sql = participant_select() + " WHERE id = ?";
    return one_participant(sql, id);
  }
  std::vector<ParticipantRecord> participants(const std::string& study, std::int64_t after_seq) override {
    return db_.read([&](Connection& c) {
      static const std::string sql = participant_select() + " WHERE " + d.study_scan + " = ? AND seq > ? ORDER BY seq";
      auto q = c.prepare(sql);
      q.bind(study).bind(after_seq);
      std::vector<ParticipantRecord> out;
      while (q.step()) out.push_back(read_participant(q));
      return out;
    });
  }
  bool set_excluded(const std::string& id, bool excluded) override {
    return db_.write([&](Connection& c) {
      static const std::string sql =
          std::string("UPDATE participants SET excluded = ?, updated_at = ") + d.now + " WHERE id = ?";
      return c.prepare(sql).bind(excluded).bind(id).run() > 0;
    });
  }
  bool set_tab(const std::string& id, const std::string& tab) override {
    return db_.write([&](Connection& c) {
      return c.prepare("UPDATE participants SET tab = ? WHERE id = ?").bind(tab).bind(id).run() > 0;
    });
  }
  void add_tab_conflict(const std::string& id) override {
    db_.write([&](Connection& c) {
      c.prepare("UPDATE participants SET tab_conflicts = tab_conflicts + 1 WHERE id = ?").bind(id).run();
      return true;
    });
  }

  int time_out(const std::string& study, const TimeOutRule& rule, const std::string& participant) override {
    return db_.write([&](Connection& c) { return time_out_in(c, study, rule, participant); });
  }
  bool set_active(const std::string& id, std::int64_t now_ms) override {
    return db_.write([&](Connection& c) {
      return c.prepare("UPDATE participants SET active_ms = ? WHERE id = ?").bind(now_ms).bind(id).run() > 0;
    });
  }
  bool restore(const std::string& id, std::int64_t now_ms) override {
    return db_.write([&](Connection& c) {
      static const std::string sql = std::string("UPDATE participants SET timed_out_ms = NULL, active_ms = ?, ") +
                                     "updated_at = " + d.now + " WHERE id = ? AND timed_out_ms IS NOT NULL";
      return c.prepare(sql).bind(now_ms).bind(id).run() > 0;
    });
  }

  bool put_answer(const std::string& participant, const std::string& kind, const std::string& payload,
                  const std::vector<QuestionnaireItem>& items, const Progress& next) override {
    return db_.write([&](Connection& c) {
      if (!insert_answer(c, participant, kind, payload)) return false;
      insert_items(c, items);
      set_progress(c, participant, next);
      return true;
    });
  }
  std::optional<std::string> answer(const std::string& participant, const std::string& kind) override {
    return db_.read([&](Connection& c) -> std::optional<std::string> {
      auto q = c.prepare("SELECT payload FROM answers WHERE participant = ? AND kind = ?");
      q.bind(participant).bind(kind);
      if (!q.step()) return std::nullopt;
      return q.text(0);
    });
  }

  bool start_mission(const MissionRecord& m, const std::vector<QuestionnaireItem>& items,
                     const Progress& next) override {
    return db_.write([&](Connection& c) {
      static const std::string sql = std::string(d.insert_once) +
                                     " missions (participant, position, strategy, layout_seed, preference_health, "
                                     "initial_trust, measures, started_at, preference_weights) VALUES (?, ?, ?, ?, ?, "
                                     "?, NULL, " +
                                     d.now + ", ?)" + d.insert_once_end;
      const auto n = c.prepare(sql)
                         .bind(m.participant)
                         .bind(m.position)
                         .bind(m.strategy)
                         .bind(static_cast<std::int64_t>(m.layout_seed))
                         .bind(m.preference_health)
                         .bind(m.initial_trust)
                         .bind(weights_text(m))
                         .run();
      if (n == 0) return false;
      insert_items(c, items);
      set_progress(c, m.participant, next);
      return true;
    });
  }
  std::vector<MissionRecord> missions(const std::string& participant) override {
    return db_.read([&](Connection& c) { return read_missions(c, participant); });
  }

  bool put_choice(const TrialRecord& t, const Progress& next) override {
    return db_.write([&](Connection& c) {
      static const std::string sql = std::string(d.insert_once) +
                                     " trials (participant, mission, site, after_scan, recommendation, action, threat, "
                                     "decision_ms, wait_ends_ms, chosen_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, " +
                                     d.now + ")" + d.insert_once_end;
      const auto n = c.prepare(sql)
                         .bind(t.participant)
                         .bind(t.mission)
                         .bind(t.site)
                         .bind(t.after_scan)
                         .bind(t.recommendation)
                         .bind(t.action)
                         .bind(t.threat)
                         .bind(t.decision_ms)
                         .bind(t.wait_ends_ms)
                         .run();
      if (n == 0) return false;
      set_progress(c, t.participant, next);
      return true;
    });
  }
  bool put_trust_report(const std::string& participant, int mission, int site, double trust_report,
                        const std::string& record, const std::optional<std::string>& mission_measures,
                        const Progress& next) override {
    return db_.write([&](Connection& c) {
      static const std::string sql = std::string("UPDATE trials SET trust_report = ?, record = ?, reported_at = ") +
                                     d.now +
                                     " WHERE participant = ? AND mission = ? AND site = ? AND trust_report IS NULL";
      const auto n = c.prepare(sql).bind(trust_report).bind(record).bind(participant).bind(mission).bind(site).run();
      if (n == 0) return false;
      if (mission_measures) set_mission_measures(c, participant, mission, *mission_measures);
      set_progress(c, participant, next);
      return true;
    });
  }
  std::vector<TrialRecord> trials(const std::string& participant) override {
    return db_.read([&](Connection& c) { return read_trials(c, participant, true); });
  }
  std::optional<ParticipantSnapshot> snapshot(const std::string& id) override {
    return db_.snapshot([&](Connection& c) -> std::optional<ParticipantSnapshot> {
      static const std::string sql = participant_select() + " WHERE id = ?";
      // `q` stays stepped until the end: with SQLite that holds the read snapshot open across the other reads.
      auto q = c.prepare(sql);
      q.bind(id);
      if (!q.step()) return std::nullopt;
      ParticipantSnapshot out{read_participant(q), read_missions(c, id), read_trials(c, id, false)};
      return out;
    });
  }

  bool put_questionnaire(const std::string& participant, const std::string& kind, int mission,
                         const std::vector<QuestionnaireItem>& items, const std::string& mission_measures,
                         const Progress& next) override {
    return db_.write([&](Connection& c) {
      if (!insert_answer(c, participant, kind, "{}")) return false;
      insert_items(c, items);
      set_mission_measures(c, participant, mission, mission_measures);
      set_progress(c, participant, next);
      return true;
    });
  }
  std::vector<QuestionnaireItem> questionnaire_items(const std::string& participant) override {
    return db_.read([&](Connection& c) {
      static const std::string sql =
          std::string(
              "SELECT participant, mission, instrument, item, response, position FROM questionnaire_items WHERE "
              "participant = ? ORDER BY mission, ") +
          d.item_order;
      auto q = c.prepare(sql);
      q.bind(participant);
      std::vector<QuestionnaireItem> out;
      while (q.step()) out.push_back({q.text(0), q.integer(1), q.text(2), q.text(3), q.text(4), q.integer(5)});
      return out;
    });
  }

  std::vector<TrialTimes> trial_times(const std::string& study) override {
    return db_.read([&](Connection& c) {
      auto q = c.prepare(
          "SELECT t.participant, t.mission, t.site, t.chosen_at, t.reported_at, t.decision_ms FROM participants p "
          "JOIN trials t ON "
          "t.participant = p.id WHERE p.study = ? ORDER BY t.participant, t.mission, t.site");
      q.bind(study);
      std::vector<TrialTimes> out;
      while (q.step()) {
        TrialTimes t{q.text(0), q.integer(1), q.integer(2), q.text(3), std::nullopt};
        if (!q.null(4)) t.reported_at = q.text(4);
        t.decision_ms = q.optional_real(5);
        out.push_back(std::move(t));
      }
      return out;
    });
  }
  std::map<std::string, std::string> answer_times(const std::string& study, const std::string& kind) override {
    return db_.read([&](Connection& c) {
      auto q = c.prepare(
          "SELECT a.participant, a.created_at FROM participants p JOIN answers a ON a.participant = p.id WHERE "
          "p.study = ? AND a.kind = ?");
      q.bind(study).bind(kind);
      std::map<std::string, std::string> out;
      while (q.step()) out[q.text(0)] = q.text(1);
      return out;
    });
  }

  bool append_events(const std::string& participant, const std::vector<EventRecord>& events,
                     std::optional<std::int64_t> cap, std::optional<std::int64_t> max_bytes) override {
    return db_.write([&](Connection& c) {
      std::int64_t seq = lock_events(c, participant);
      if (cap && seq + static_cast<std::int64_t>(events.size()) > *cap) return false;
      if (max_bytes) {
        std::int64_t bytes = 0;
        for (const auto& e : events) bytes += static_cast<std::int64_t>(e.detail.size());
        static const std::string sql =
            std::string("SELECT COALESCE(SUM(") + d.detail_bytes + "), 0) FROM events WHERE participant = ?";
        auto q = c.prepare(sql);
        q.bind(participant);
        if (q.step()) bytes += q.int64(0);
        if (bytes > *max_bytes) return false;
      }
      for (const auto& e : events) insert_event(c, participant, ++seq, e);
      return true;
    });
  }
  bool append_event_once(const EventRecord& e) override {
    return db_.write([&](Connection& c) {
      const std::int64_t seq = lock_events(c, e.participant);
      auto q = c.prepare("SELECT 1 FROM events WHERE participant = ? AND event = ? AND mission = ? AND site = ?");
      q.bind(e.participant).bind(e.event).bind(e.mission).bind(e.site);
      if (q.step()) return false;
      insert_event(c, e.participant, seq + 1, e);
      return true;
    });
  }
  std::vector<EventRecord> events(const std::string& participant) override {
    return db_.read([&](Connection& c) {
      static const std::string sql = event_select() + " WHERE e.participant = ? ORDER BY e.seq";
      auto q = c.prepare(sql);
      q.bind(participant);
      std::vector<EventRecord> out;
      while (q.step()) out.push_back(read_event(q));
      return out;
    });
  }
  std::vector<EventRecord> study_events(const std::string& study) override {
    return db_.read([&](Connection& c) {
      static const std::string sql =
          event_select() + " JOIN participants p ON p.id = e.participant WHERE p.study = ? ORDER BY p.seq, e.seq";
      auto q = c.prepare(sql);
      q.bind(study);
      std::vector<EventRecord> out;
      while (q.step()) out.push_back(read_event(q));
      return out;
    });
  }

  CredentialRecord put_credential(const CredentialRecord& cr) override {
    return db_.write([&](Connection& c) {
      static const std::string sql = std::string(
                                         "INSERT INTO credentials (id, kind, study, hash, origin, label, max_agents, "
                                         "max_sites, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ") +
                                     d.now +
                                     ") ON CONFLICT (study, hash) DO UPDATE SET label = excluded.label, max_agents = "
                                     "excluded.max_agents, max_sites = excluded.max_sites";
      c.prepare(sql)
          .bind(cr.id)
          .bind(cr.kind)
          .bind(cr.study)
          .bind(cr.hash)
          .bind(cr.origin)
          .bind(cr.label)
          .bind(cr.max_agents)
          .bind(cr.max_sites)
          .run();
      static const std::string select = credential_select() + " WHERE c.study = ? AND c.hash = ?";
      auto q = c.prepare(select);
      q.bind(cr.study).bind(cr.hash);
      if (!q.step()) throw StoreError("database: the credential just stored cannot be read back");
      return read_credential(q);
    });
  }
  std::vector<CredentialRecord> credentials(const std::string& study, const std::string& kind) override {
    return db_.read([&](Connection& c) {
      static const std::string sql =
          credential_select() + " WHERE c.study = ? AND c.kind = ? ORDER BY c.created_at, c.id";
      auto q = c.prepare(sql);
      q.bind(study).bind(kind);
      std::vector<CredentialRecord> out;
      while (q.step()) out.push_back(read_credential(q));
      return out;
    });
  }
  bool revoke_credential(const std::string& study, const std::string& id) override {
    return db_.write([&](Connection& c) {
      static const std::string sql = std::string("UPDATE credentials SET revoked_at = COALESCE(revoked_at, ") + d.now +
                                     ") WHERE study = ? AND id = ?";
      return c.prepare(sql).bind(study).bind(id).run() > 0;
    });
  }

  AgentCreation create_agent(const AgentRecord& a, int max_agents) override {
    return db_.write([&](Connection& c) {
      if (a.credential) {
        // Creations with one credential run one after another, in every server process (SQLite: the write
        // transaction; PostgreSQL: FOR UPDATE); the count below then sees every agent committed before.
        static const std::string lock = std::string("SELECT revoked_at FROM credentials WHERE id = ?") + d.for_update;
        {
          auto q = c.prepare(lock);
          q.bind(*a.credential);
          if (!q.step() || !q.null(0)) return AgentCreation::revoked;
        }
        auto n = c.prepare("SELECT COUNT(*) FROM agents WHERE credential = ?");
        n.bind(*a.credential);
        if (n.step() && n.int64(0) >= max_agents) return AgentCreation::at_cap;
      }
      static const std::string sql = std::string(
                                         "INSERT INTO agents (id, token, study, participant, strategy, "
                                         "initial_trust, config, credential, created_at) VALUES (?, ?, ?, ?, "
                                         "?, ?, ?, ?, ") +
                                     d.now + ")";
      c.prepare(sql)
          .bind(a.id)
          .bind(a.token)
          .bind(a.study)
          .bind(a.participant)
          .bind(a.strategy)
          .bind(a.initial_trust)
          .bind(a.config)
          .bind(a.credential)
          .run();
      return AgentCreation::created;
    });
  }
  std::optional<AgentRecord> agent(const std::string& id) override {
    return db_.read([&](Connection& c) -> std::optional<AgentRecord> {
      auto q = c.prepare(
          "SELECT id, token, study, participant, strategy, initial_trust, config, credential FROM agents WHERE id = ?");
      q.bind(id);
      if (!q.step()) return std::nullopt;
      AgentRecord a{q.text(0), q.text(1), q.text(2), q.text(3), q.text(4), q.real(5), q.text(6), std::nullopt};
      if (!q.null(7)) a.credential = q.text(7);
      return a;
    });
  }
  bool put_agent_scan(const std::string& agent, int site, double after_scan) override {
    return db_.write([&](Connection& c) {
      static const std::string sql =
          std::string(d.insert_once) + " agent_sites (agent, site, after_scan) VALUES (?, ?, ?)" + d.insert_once_end;
      return c.prepare(sql).bind(agent).bind(site).bind(after_scan).run() > 0;
    });
  }
  bool put_agent_outcome(const std::string& agent, int site, int action, int threat, double trust_report,
                         const std::string& record) override {
    return db_.write([&](Connection& c) {
      return c.prepare(
                  "UPDATE agent_sites SET action = ?, threat = ?, trust_report = ?, record = ? WHERE agent = ? AND "
                  "site = ? AND record IS NULL")
                 .bind(action)
                 .bind(threat)
                 .bind(trust_report)
                 .bind(record)
                 .bind(agent)
                 .bind(site)
                 .run() > 0;
    });
  }
  std::vector<AgentSiteRecord> agent_sites(const std::string& agent) override {
    return db_.read([&](Connection& c) {
      auto q = c.prepare(
          "SELECT agent, site, after_scan, action, threat, trust_report, record FROM agent_sites WHERE agent = ? "
          "ORDER BY site");
      q.bind(agent);
      std::vector<AgentSiteRecord> out;
      while (q.step()) {
        out.push_back({q.text(0), q.integer(1), q.real(2), q.optional_integer(3), q.optional_integer(4),
                       q.optional_real(5), q.text(6)});
      }
      return out;
    });
  }

  bool add_account(const AccountRecord& a) override {
    return db_.write([&](Connection& c) {
      static const std::string sql = std::string(d.insert_once) +
                                     " accounts (name, role, password_hash, must_change, created_at, password_set_at) "
                                     "VALUES (?, ?, ?, ?, " +
                                     d.now + ", " + d.now + ")" + d.insert_once_end;
      return c.prepare(sql).bind(a.name).bind(a.role).bind(a.password_hash).bind(a.must_change ? 1 : 0).run() > 0;
    });
  }
  std::optional<AccountRecord> account(const std::string& name) override {
    return db_.read([&](Connection& c) -> std::optional<AccountRecord> {
      static const std::string sql = account_select() + " WHERE name = ?";
      auto q = c.prepare(sql);
      q.bind(name);
      if (!q.step()) return std::nullopt;
      return read_account(q);
    });
  }
  std::vector<AccountRecord> accounts() override {
    return db_.read([&](Connection& c) {
      static const std::string sql = account_select() + " ORDER BY name";
      auto q = c.prepare(sql);
      std::vector<AccountRecord> out;
      while (q.step()) out.push_back(read_account(q));
      return out;
    });
  }
  bool remove_account(const std::string& name) override {
    return db_.write([&](Connection& c) {
      c.prepare("DELETE FROM admin_sessions WHERE account = ?").bind(name).run();
      return c.prepare("DELETE FROM accounts WHERE name = ?").bind(name).run() > 0;
    });
  }
  bool set_password(const std::string& name, const std::string& hash, bool must_change) override {
    return db_.write([&](Connection& c) {
      c.prepare("DELETE FROM admin_sessions WHERE account = ?").bind(name).run();
      static const std::string sql = std::string(
                                         "UPDATE accounts SET password_hash = ?, must_change = ?, "
                                         "password_set_at = ") +
                                     d.now + " WHERE name = ?";
      return c.prepare(sql).bind(hash).bind(must_change ? 1 : 0).bind(name).run() > 0;
    });
  }
  void add_admin_session(const AdminSessionRecord& s, std::int64_t now_ms) override {
    db_.write([&](Connection& c) {
      c.prepare("DELETE FROM admin_sessions WHERE expires_ms <= ?").bind(now_ms).run();
      static const std::string sql =
          std::string("INSERT INTO admin_sessions (hash, account, created_at, expires_ms) VALUES (?, ?, ") + d.now +
          ", ?)";
      c.prepare(sql).bind(s.hash).bind(s.account).bind(s.expires_ms).run();
      return true;
    });
  }
  std::optional<AdminSessionRecord> admin_session(const std::string& hash) override {
    return db_.read([&](Connection& c) -> std::optional<AdminSessionRecord> {
      auto q = c.prepare("SELECT hash, account, expires_ms, created_at FROM admin_sessions WHERE hash = ?");
      q.bind(hash);
      if (!q.step()) return std::nullopt;
      AdminSessionRecord s;
      s.hash = q.text(0);
      if (!q.null(1)) s.account = q.text(1);
      s.expires_ms = q.int64(2);
      s.created_at = q.text(3);
      return s;
    });
  }
  bool remove_admin_session(const std::string& hash) override {
    return db_.write(
        [&](Connection& c) { return c.prepare("DELETE FROM admin_sessions WHERE hash = ?").bind(hash).run() > 0; });
  }
  void append_audit(const AuditRecord& r) override {
    db_.write([&](Connection& c) {
      static const std::string sql =
          std::string("INSERT INTO audit_log (at, actor, client, action, detail, status) VALUES (") + d.now +
          ", ?, ?, ?, ?, ?)";
      c.prepare(sql).bind(r.actor).bind(r.client).bind(r.action).bind(r.detail).bind(r.status).run();
      return true;
    });
  }
  std::vector<AuditRecord> audit(std::int64_t after_seq, int limit) override {
    return db_.read([&](Connection& c) {
      auto q = c.prepare(
          "SELECT seq, at, actor, client, action, detail, status FROM (SELECT * FROM audit_log WHERE seq > ? ORDER "
          "BY seq DESC LIMIT ?) newest ORDER BY seq");
      q.bind(after_seq).bind(limit);
      std::vector<AuditRecord> out;
      while (q.step()) out.push_back({q.int64(0), q.text(1), q.text(2), q.text(3), q.text(4), q.text(5), q.integer(6)});
      return out;
    });
  }

 private:
  void migrate(const std::vector<Migration>& all) {
    db_.write([&](Connection& c) {
      db_.lock_migrations(c);
      c.exec_script(
          "CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, name TEXT NOT NULL, "
          "applied_at TEXT NOT NULL)");
      const int current = stored_version(c);
      if (current > last_version(all)) {
        throw StoreError(db_.where() + ": schema version " + std::to_string(current) +
                         " is newer than this tava knows (" + std::to_string(last_version(all)) +
                         "); use a newer tava");
      }
      for (const auto& m : all) {
        const int version = migration_version(m);
        if (version <= current) continue;
        try {
          c.exec_script(m.sql);
        } catch (const StoreError& e) {
          throw StoreError(db_.where() + ": migration " + d.migration_folder + m.name + " failed (" + e.what() + ")");
        }
        static const std::string sql =
            std::string("INSERT INTO schema_migrations (version, name, applied_at) VALUES (?, ?, ") + d.now + ")";
        c.prepare(sql).bind(version).bind(m.name).run();
      }
      return true;
    });
  }
  // Read-only: the database must be at this build's version (no migration can run).
  void require_version(int version) {
    db_.read([&](Connection& c) {
      const int current = stored_version(c);
      if (current != version) {
        throw StoreError(db_.where() + ": schema version " + std::to_string(current) + ", this tava reads version " +
                         std::to_string(version) + " (tava migrate --db, or tava of the database's version)");
      }
      return true;
    });
  }
  static int stored_version(Connection& c) {
    auto q = c.prepare("SELECT COALESCE(MAX(version), 0) FROM schema_migrations");
    return q.step() ? q.integer(0) : 0;
  }

  bool insert_answer(Connection& c, const std::string& participant, const std::string& kind,
                     const std::string& payload) {
    static const std::string sql = std::string(d.insert_once) +
                                   " answers (participant, kind, payload, created_at) VALUES (?, ?, ?, " + d.now + ")" +
                                   d.insert_once_end;
    return c.prepare(sql).bind(participant).bind(kind).bind(payload).run() > 0;
  }
  static void insert_items(Connection& c, const std::vector<QuestionnaireItem>& items) {
    for (const auto& item : items) {
      c.prepare(d.item_upsert)
          .bind(item.participant)
          .bind(item.mission)
          .bind(item.instrument)
          .bind(item.item)
          .bind(item.response)
          .bind(item.position)
          .run();
    }
  }
  static void set_mission_measures(Connection& c, const std::string& participant, int mission,
                                   const std::string& measures) {
    c.prepare("UPDATE missions SET measures = ? WHERE participant = ? AND position = ?")
        .bind(measures)
        .bind(participant)
        .bind(mission)
        .run();
  }
  // Within write(): TimeOutRule applied to the study's participants (or to `participant` alone).
  static int time_out_in(Connection& c, const std::string& study, const TimeOutRule& rule,
                         const std::string& participant) {
    if (rule.steps.empty()) return 0;
    std::string sql =
        "UPDATE participants SET timed_out_ms = ? WHERE study = ? AND timed_out_ms IS NULL AND excluded = 0 AND "
        "active_ms < ? AND step IN (?";
    for (std::size_t i = 1; i < rule.steps.size(); ++i) sql += ", ?";
    sql += participant.empty() ? ")" : ") AND id = ?";
    auto q = c.prepare(sql);
    q.bind(rule.now_ms).bind(study).bind(rule.silent_before_ms);
    for (const auto& step : rule.steps) q.bind(step);
    if (!participant.empty()) q.bind(participant);
    return static_cast<int>(q.run());
  }
  static void set_progress(Connection& c, const std::string& participant, const Progress& next) {
    static const std::string sql =
        std::string("UPDATE participants SET step = ?, mission = ?, site = ?, updated_at = ") + d.now + " WHERE id = ?";
    c.prepare(sql).bind(next.step).bind(next.mission).bind(next.site).bind(participant).run();
  }

  // missions.preference_weights: NULL for [preference_health, 1 − preference_health], else a JSON list.
  static std::optional<std::string> weights_text(const MissionRecord& m) {
    const auto& w = m.preference_weights;
    if (w.empty() || (w.size() == 2 && w[0] == m.preference_health && w[1] == 1.0 - m.preference_health))
      return std::nullopt;
    std::string out = "[";
    for (std::size_t k = 0; k < w.size(); ++k) {
      char text[32];
      std::snprintf(text, sizeof text, "%.17g", w[k]);
      if (k > 0) out += ',';
      out += text;
    }
    return out + "]";
  }
  static std::vector<double> weights_of(const std::string& text, double preference_health, const std::string& where) {
    if (text.empty()) return {preference_health, 1.0 - preference_health};
    std::vector<double> out;
    const char* p = text.c_str();
    if (*p++ != '[') throw StoreError(where + ": preference_weights '" + text + "' is not a list of numbers");
    while (*p != ']') {
      char* end = nullptr;
      out.push_back(std::strtod(p, &end));
      if (end == p || (*end != ',' && *end != ']'))
        throw StoreError(where + ": preference_weights '" + text + "' is not a list of numbers");
      p = *end == ',' ? end + 1 : end;
    }
    return out;
  }
  static std::vector<MissionRecord> read_missions(Connection& c, const std::string& participant) {
    auto q = c.prepare(
        "SELECT participant, position, strategy, layout_seed, preference_health, initial_trust, measures, "
        "preference_weights FROM missions WHERE participant = ? ORDER BY position");
    q.bind(participant);
    std::vector<MissionRecord> out;
    while (q.step()) {
      out.push_back({q.text(0), q.integer(1), q.text(2), static_cast<std::uint64_t>(q.int64(3)), q.real(4), q.real(5),
                     q.text(6), weights_of(q.text(7), q.real(4), "participant " + q.text(0))});
    }
    return out;
  }
  static std::vector<TrialRecord> read_trials(Connection& c, const std::string& participant, bool with_record) {
    static const std::string with = trials_select("record"), without = trials_select("''");
    auto q = c.prepare(with_record ? with : without);
    q.bind(participant);
    std::vector<TrialRecord> out;
    while (q.step()) {
      out.push_back({q.text(0), q.integer(1), q.integer(2), q.real(3), q.integer(4), q.integer(5), q.integer(6),
                     q.optional_real(7), q.optional_real(8), q.text(9),
                     q.null(10) ? std::nullopt : std::optional<std::int64_t>(q.int64(10))});
    }
    return out;
  }
  static std::string trials_select(const char* record) {
    return std::string(
               "SELECT participant, mission, site, after_scan, recommendation, action, threat, decision_ms, "
               "trust_report, ") +
           record + ", wait_ends_ms FROM trials WHERE participant = ? ORDER BY mission, site";
  }

  // Within write(): serialises the participant's appends (PostgreSQL: the participant's row FOR UPDATE;
  // SQLite: the write transaction) and returns their last seq (0: none).
  static std::int64_t lock_events(Connection& c, const std::string& participant) {
    static const std::string lock = std::string("SELECT id FROM participants WHERE id = ?") + d.for_update;
    {
      auto q = c.prepare(lock);
      q.bind(participant);
      if (!q.step()) throw StoreError("database: events of an unknown participant '" + participant + "'");
    }
    auto q = c.prepare("SELECT COALESCE(MAX(seq), 0) FROM events WHERE participant = ?");
    q.bind(participant);
    return q.step() ? q.int64(0) : 0;
  }
  static void insert_event(Connection& c, const std::string& participant, std::int64_t seq, const EventRecord& e) {
    static const std::string sql = std::string(
                                       "INSERT INTO events (participant, seq, at, client_ms, mission, site, event, "
                                       "detail) VALUES (?, ?, ") +
                                   d.now + ", ?, ?, ?, ?, ?)";
    c.prepare(sql)
        .bind(participant)
        .bind(seq)
        .bind(e.client_ms)
        .bind(e.mission)
        .bind(e.site)
        .bind(e.event)
        .bind(e.detail)
        .run();
  }
  static std::string event_select() {
    return "SELECT e.participant, e.seq, e.at, e.client_ms, e.mission, e.site, e.event, e.detail FROM events e";
  }
  template <class Statement>
  static EventRecord read_event(const Statement& q) {
    return {q.text(0), q.int64(1), q.text(2), q.optional_real(3), q.integer(4), q.integer(5), q.text(6), q.text(7)};
  }

  static std::string account_select() {
    return "SELECT name, role, password_hash, must_change, created_at, password_set_at FROM accounts";
  }
  template <class Statement>
  static AccountRecord read_account(const Statement& q) {
    return {q.text(0), q.text(1), q.text(2), q.integer(3) != 0, q.text(4), q.text(5)};
  }
  static std::string credential_select() {
    return "SELECT c.id, c.kind, c.study, c.hash, c.origin, c.label, c.max_agents, c.max_sites, c.created_at, "
           "c.revoked_at, (SELECT COUNT(*) FROM agents a WHERE a.credential = c.id) + (SELECT COUNT(*) FROM "
           "participants p WHERE p.credential = c.id) FROM credentials c";
  }
  template <class Statement>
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
  static std::string participant_columns() {
    return "id, study, token, recruitment_key, recruitment, pilot, excluded, latin_row, step, mission, site, "
           "created_at, updated_at, seq, tab, tab_conflicts, study_version, active_ms, timed_out_ms, source";
  }
  static std::string participant_select() { return "SELECT " + participant_columns() + " FROM participants"; }
  template <class Statement>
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
    p.tab = q.text(14), p.tab_conflicts = q.integer(15);
    p.study_version = q.integer(16);
    if (!q.null(17)) p.active_ms = q.int64(17);
    if (!q.null(18)) p.timed_out_ms = q.int64(18);
    p.source = q.text(19);
    return p;
  }
  // The stored study `id` with its newest version (StoreError when it is not stored).
  static StoredStudy read_study(Connection& c, const std::string& id) {
    auto q = c.prepare(
        "SELECT s.state, s.origin, v.version, v.definition FROM studies s JOIN study_versions v ON v.study = s.id "
        "WHERE s.id = ? ORDER BY v.version DESC LIMIT 1");
    q.bind(id);
    if (!q.step()) throw StoreError("database: study '" + id + "' has no stored version");
    return {id, q.text(0), q.text(1), q.integer(2), q.text(3)};
  }
  std::optional<ParticipantRecord> one_participant(const std::string& sql, const std::string& value) {
    return db_.read([&](Connection& c) -> std::optional<ParticipantRecord> {
      auto q = c.prepare(sql);
      q.bind(value);
      if (!q.step()) return std::nullopt;
      return read_participant(q);
    });
  }

  Backend db_;
};

}  // namespace tava::store::detail

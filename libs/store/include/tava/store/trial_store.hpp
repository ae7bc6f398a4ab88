// The experiment server's persistence: participants, their answers, missions, trials and questionnaires, and
// the agents of the agent API. `TrialStore` is the interface the service writes through (virtual: the backend
// is chosen at run time: SQLite or PostgreSQL, open_store.hpp); `open_sqlite_store` is the default implementation.
//
// Contract of every write: it is one transaction, committed durably before the call returns (the server
// acknowledges an answer only after the call returned), and it never overwrites a stored answer: a repeated
// write leaves the stored row as it is and says so (`inserted == false`), so the caller can answer a repeated
// send with what was stored. Progress (step, mission, site) is updated in the same transaction as the answer.
// Payloads marked JSON are opaque text to the store.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tava/core/error.hpp"

namespace tava::store {

// The database cannot be opened, migrated or written (I/O error, disk full, corrupt file, newer schema).
// Exit code 74 (EX_IOERR). A stored study whose definition differs is InvalidInput instead.
class StoreError : public Error {
 public:
  explicit StoreError(const std::string& message) : Error(message, ExitCode::io) {}
};

// Where a participant is: the step's name (opaque to the store: the protocol of libs/server/protocol.hpp gives
// it its meaning), mission position and site, 1-based (0 = none).
struct Progress {
  std::string step;
  int mission = 0;
  int site = 0;
  bool operator==(const Progress&) const = default;
};

struct StudyVersion {
  int version = 1;         // 1, 2, …: a later version differs in participant-facing texts only (migration 008)
  std::string definition;  // the study file's text as registered (study::to_toml(study, false))
  std::string created_at;  // UTC ISO 8601, server clock
};

// A study as stored (migration 008): its lifecycle state ("draft", "pilot", "live", "paused", "closed"; the
// server gives them their meaning), where it came from ("command_line" or "admin": added at run time, served
// again at every start) and its newest version.
struct StoredStudy {
  std::string id, state, origin;
  int version = 1;
  std::string definition;  // of the newest version
};

struct ParticipantRecord {
  std::int64_t seq = 0;  // enrolment order in the database (1, 2, …; the number in the id)
  std::string id, study, token;
  std::optional<std::string> recruitment_key;  // the case-folded recruitment id (PROLIFIC_PID or workerId)
  std::string recruitment;                     // JSON object
  bool pilot = false, excluded = false;
  int latin_row = 0;
  Progress progress;
  std::string created_at, updated_at;
  // Migration 007: the newest page load's tab id (empty: none yet) and the answers refused from older tabs.
  std::string tab{};
  int tab_conflicts = 0;
  int study_version = 1;  // migration 008: the version of the study's texts they enrolled with
  // Migration 009: the last activity and the time-out (server clock, ms since the Unix epoch; empty: none, or
  // not timed out) and who took part ("human" or "loadtest").
  std::optional<std::int64_t> active_ms{}, timed_out_ms{};
  std::string source = "human";
};

// The time-out of silent participants (migration 009): a participant of the study at one of `steps` (those
// that wait for an answer of theirs), neither excluded nor timed out, whose last activity is before
// `silent_before_ms` is timed out at `now_ms` (server clock, ms since the Unix epoch).
struct TimeOutRule {
  std::vector<std::string> steps;
  std::int64_t now_ms = 0, silent_before_ms = 0;
};

struct NewParticipant {
  std::string study, token;
  std::optional<std::string> recruitment_key;
  std::string recruitment = "{}";  // JSON object
  bool pilot = false;
  Progress progress;
  std::optional<std::string> credential;  // the pilot link (credential id) it came through
  int study_version = 1;                  // the study's version they enrol with (StoredStudy::version)
  // Participants at these steps hold no Latin-square row (enroll's counts leave them out), e.g. declined ones.
  std::vector<std::string> free_steps;
  std::string source = "human";  // "human" or "loadtest"
  // The enrolment (server clock, ms since the Unix epoch); none: not known (never timed out before the
  // participant's first request sets it).
  std::optional<std::int64_t> active_ms{};
  // Applied in the enrolment's transaction before the rows are counted (timed-out participants free theirs).
  std::optional<TimeOutRule> time_out{};
};
// Whether participants at `step` hold no Latin-square row for the enrolment of `p` (one of its free_steps).
inline bool is_free_step(const NewParticipant& p, const std::string& step) {
  return std::find(p.free_steps.begin(), p.free_steps.end(), step) != p.free_steps.end();
}

struct EnrollResult {
  ParticipantRecord participant;
  bool created = false;  // false: the recruitment key was already enrolled, this is that participant
};

struct MissionRecord {
  std::string participant;
  int position = 0;  // 1-based
  std::string strategy;
  std::uint64_t layout_seed = 0;
  double preference_health = 0.0, initial_trust = 0.0;
  std::string measures;  // JSON, empty until the mission's last site was reported
  // The stated weights, one per objective (migration 006); stored as NULL when they are
  // [preference_health, 1 − preference_health], and read back as that.
  std::vector<double> preference_weights;
};

struct TrialRecord {
  std::string participant;
  int mission = 0, site = 0;  // 1-based
  double after_scan = 0.0;
  int recommendation = 0, action = 0, threat = 0;
  std::optional<double> decision_ms;
  std::optional<double> trust_report;  // empty until the trust report
  std::string record;                  // JSON, empty until the trust report
  // Migration 007: when the real wait of the chosen action ends (server clock, ms since the Unix epoch); empty:
  // no wait.
  std::optional<std::int64_t> wait_ends_ms{};
};

// When a site's answers were stored (server clock, the stores' UTC text with milliseconds).
struct TrialTimes {
  std::string participant;
  int mission = 0, site = 0;
  std::string chosen_at;                   // the choice
  std::optional<std::string> reported_at;  // the trust report (empty until then)
  std::optional<double> decision_ms{};     // the choice's decision time as the page measured it
};

// A participant with their missions and trials, read together (what one request of theirs needs).
struct ParticipantSnapshot {
  ParticipantRecord participant;
  std::vector<MissionRecord> missions;  // by position
  std::vector<TrialRecord> trials;      // by mission, site; without `record` (empty: trials() has it)
};

struct QuestionnaireItem {
  std::string participant;
  int mission = 0;  // 0: not tied to a mission (demographics)
  std::string instrument, item, response;
  int position = 0;  // the 1-based place the item was shown at (0: not recorded)
};

struct AgentRecord {
  std::string id, token, study, participant, strategy;
  double initial_trust = 0.0;
  std::string config;                     // JSON
  std::optional<std::string> credential;  // the agent key (credential id) that made it
};

// A secret the researcher hands out, stored as its SHA-256 only: an agent key (the agent API) or a pilot link
// (enrolment as a pilot participant). Made on the admin page (origin "admin") or given to `tava serve`
// (origin "command_line", agent keys only; the row is refreshed at every start).
struct CredentialRecord {
  std::string id, kind, study, hash, origin, label;  // kind: "agent_key" | "pilot_link"; hash: hex
  std::optional<int> max_agents, max_sites;          // agent keys: agents it may make; sites per agent (none: N)
  std::string created_at;                            // as stored (set by the store)
  std::optional<std::string> revoked_at;
  std::int64_t uses = 0;  // read only: agents made with it (agent keys), participants enrolled (pilot links)
};

// One event of a participant's events stream (events.csv of data.md): what the server saw (a site's prompt
// served, an answer stored, a reload) or what the page reported (POST /api/events).
struct EventRecord {
  std::string participant;
  std::int64_t seq = 0;             // set by the store: the participant's events numbered 1, 2, … as stored
  std::string at;                   // set by the store: when stored (server clock, the stores' UTC text)
  std::optional<double> client_ms;  // the page's clock: ms since it loaded; empty: a server event
  int mission = 0, site = 0;        // 0: none
  std::string event;
  std::string detail = "{}";  // JSON object
  bool operator==(const EventRecord&) const = default;
};

// An admin account (tava accounts; docs/api.md "Admin accounts"): its password as libsodium's Argon2id text only.
struct AccountRecord {
  std::string name, role;                   // role: "owner" | "researcher" | "viewer"
  std::string password_hash;                // crypto_pwhash_str
  bool must_change = true;                  // a one-time password: the first login must set a new one
  std::string created_at, password_set_at;  // set by the store
};

// A dashboard session: the SHA-256 (hex) of its cookie value, never the value.
struct AdminSessionRecord {
  std::string hash;
  std::optional<std::string> account;  // none: the admin token or the one-time login link (owner rights)
  std::int64_t expires_ms = 0;         // ms since 1970, UTC
  std::string created_at;              // set by the store
};

// One admin write (GET /api/admin/audit): who, from where, what, the reply's status, when.
struct AuditRecord {
  std::int64_t seq = 0;  // set by the store, in the order written
  std::string at;        // set by the store
  std::string actor, client, action, detail;
  int status = 0;
};

enum class AgentCreation { created, revoked, at_cap };

struct AgentSiteRecord {
  std::string agent;
  int site = 0;  // 1-based
  double after_scan = 0.0;
  std::optional<int> action, threat;
  std::optional<double> trust_report;
  std::string record;  // JSON, empty until the outcome
};

class TrialStore {
 public:
  virtual ~TrialStore() = default;

  // One transaction. The first time: the study with `definition` as version 1, in `state`, from `origin`.
  // Afterwards: nothing when the newest version's definition is `definition`, else `definition` becomes version
  // N+1 (the caller has checked that only participant-facing texts differ: the agents of stored participants
  // are rebuilt from the design). Returns the study as stored.
  virtual StoredStudy register_study(const std::string& id, const std::string& definition,
                                     const std::string& origin = "command_line", const std::string& state = "live") = 0;
  // Every stored definition of the study, oldest (version 1) first; empty for an unknown study.
  virtual std::vector<StudyVersion> study_versions(const std::string& id) = 0;
  // Every stored study, by id, with its newest version.
  virtual std::vector<StoredStudy> studies() = 0;
  // The study's lifecycle state; false for an unknown study.
  virtual bool set_study_state(const std::string& id, const std::string& state) = 0;

  // One transaction: if the recruitment key is already enrolled in the study, that participant
  // (created = false). Otherwise a new participant whose Latin-square row is choose_row(counts), where
  // counts[r] (r < rows) is the number of participants of the same pilot group holding row r that are neither
  // excluded, nor timed out, nor at one of `participant.free_steps` (so an excluded or timed-out participant's
  // slot is given to the next one); `participant.time_out` is applied first.
  virtual EnrollResult enroll(const NewParticipant& participant, int rows,
                              const std::function<int(const std::vector<int>&)>& choose_row) = 0;
  virtual std::optional<ParticipantRecord> participant_by_token(const std::string& token) = 0;
  virtual std::optional<ParticipantRecord> participant(const std::string& id) = 0;
  // The study's participants enrolled after `after_seq` (0: all), in enrolment order.
  virtual std::vector<ParticipantRecord> participants(const std::string& study, std::int64_t after_seq = 0) = 0;
  // Returns false for an unknown id.
  virtual bool set_excluded(const std::string& id, bool excluded) = 0;
  // The participant's newest page load (migration 007): `tab` becomes the one tab whose answers are taken.
  // Returns false for an unknown id.
  virtual bool set_tab(const std::string& id, const std::string& tab) = 0;
  // One more answer refused because it came from an older tab (participants.csv tab_conflicts).
  virtual void add_tab_conflict(const std::string& id) = 0;
  // Time-outs (migration 009). time_out: applies `rule` to the study's participants (one: `participant` when
  // not empty); returns how many were timed out. set_active: the participant's last activity (false: unknown
  // id). restore: a timed-out participant active again at `now_ms`, keeping their row (false: not timed out).
  virtual int time_out(const std::string& study, const TimeOutRule& rule, const std::string& participant = "") = 0;
  virtual bool set_active(const std::string& id, std::int64_t now_ms) = 0;
  virtual bool restore(const std::string& id, std::int64_t now_ms) = 0;

  // Once-only answers, each under its `kind` (the service names them: consent, demographics, …), with their
  // questionnaire items. Returns true when inserted (and progress set to `next`); false when `kind` was already
  // stored.
  virtual bool put_answer(const std::string& participant, const std::string& kind, const std::string& payload,
                          const std::vector<QuestionnaireItem>& items, const Progress& next) = 0;
  virtual std::optional<std::string> answer(const std::string& participant, const std::string& kind) = 0;

  virtual bool start_mission(const MissionRecord& mission, const std::vector<QuestionnaireItem>& items,
                             const Progress& next) = 0;
  virtual std::vector<MissionRecord> missions(const std::string& participant) = 0;  // by position

  // The choice of a site (trust report still empty).
  virtual bool put_choice(const TrialRecord& trial, const Progress& next) = 0;
  // Completes the site's row; `mission_measures` (JSON) is stored on the mission when given (last site).
  // False when the row is missing or already has its report.
  virtual bool put_trust_report(const std::string& participant, int mission, int site, double trust_report,
                                const std::string& record, const std::optional<std::string>& mission_measures,
                                const Progress& next) = 0;
  virtual std::vector<TrialRecord> trials(const std::string& participant) = 0;  // by mission, site
  // participant(id), missions(id) and trials(id) in one consistent read, the trials without their `record`
  // JSON (the server's per-request read; the exports use trials()); empty for an unknown id.
  virtual std::optional<ParticipantSnapshot> snapshot(const std::string& id) = 0;

  // The post-mission questionnaire: a once-only answer of `kind` (empty payload), its items and the mission's
  // updated measures (JSON), once.
  virtual bool put_questionnaire(const std::string& participant, const std::string& kind, int mission,
                                 const std::vector<QuestionnaireItem>& items, const std::string& mission_measures,
                                 const Progress& next) = 0;
  virtual std::vector<QuestionnaireItem> questionnaire_items(const std::string& participant) = 0;

  // When each site's answers of the study's participants were stored, by participant, mission, site.
  virtual std::vector<TrialTimes> trial_times(const std::string& study) = 0;
  // participant id → when their once-only answer of `kind` was stored (participants who gave it only), e.g.
  // the completion.
  virtual std::map<std::string, std::string> answer_times(const std::string& study, const std::string& kind) = 0;

  // The events stream. append_events stores `events` (all of one participant, in order) in one transaction;
  // with a cap, nothing is stored when the participant would then hold more than `cap` events, or events whose
  // details add up to more than `max_bytes` bytes (returns false). append_event_once stores `event` unless the
  // participant holds an event of the same name, mission and site (returns false then). Appends of one participant run
  // one after another, in every server process.
  virtual bool append_events(const std::string& participant, const std::vector<EventRecord>& events,
                             std::optional<std::int64_t> cap = std::nullopt,
                             std::optional<std::int64_t> max_bytes = std::nullopt) = 0;
  virtual bool append_event_once(const EventRecord& event) = 0;
  virtual std::vector<EventRecord> events(const std::string& participant) = 0;  // by seq
  // Every event of the study's participants, by participant (enrolment order), then seq.
  virtual std::vector<EventRecord> study_events(const std::string& study) = 0;

  // Credentials (agent keys, pilot links). put_credential inserts one; for a (study, hash) already stored it
  // updates label and caps instead (a command-line key at every start) and keeps id and revoked_at. Returns
  // the stored row. credentials() lists a study's credentials of one kind with their uses, oldest first.
  virtual CredentialRecord put_credential(const CredentialRecord& credential) = 0;
  virtual std::vector<CredentialRecord> credentials(const std::string& study, const std::string& kind) = 0;
  // Sets revoked_at (once; false for an unknown id of the study).
  virtual bool revoke_credential(const std::string& study, const std::string& id) = 0;

  // Agents of the agent API. With a credential: one transaction that checks it is not revoked and has made
  // fewer than `max_agents` agents (serialised per credential, so the cap is exact across server processes).
  virtual AgentCreation create_agent(const AgentRecord& agent, int max_agents) = 0;
  virtual std::optional<AgentRecord> agent(const std::string& id) = 0;
  virtual bool put_agent_scan(const std::string& agent, int site, double after_scan) = 0;
  virtual bool put_agent_outcome(const std::string& agent, int site, int action, int threat, double trust_report,
                                 const std::string& record) = 0;
  virtual std::vector<AgentSiteRecord> agent_sites(const std::string& agent) = 0;  // by site

  // Admin accounts. add_account: false when the name is taken (nothing changed). remove_account and
  // set_password end the account's sessions in the same transaction.
  virtual bool add_account(const AccountRecord& account) = 0;
  virtual std::optional<AccountRecord> account(const std::string& name) = 0;
  virtual std::vector<AccountRecord> accounts() = 0;  // by name
  virtual bool remove_account(const std::string& name) = 0;
  virtual bool set_password(const std::string& name, const std::string& password_hash, bool must_change) = 0;
  // Sessions: adding one also deletes the sessions expired at `now_ms`.
  virtual void add_admin_session(const AdminSessionRecord& session, std::int64_t now_ms) = 0;
  virtual std::optional<AdminSessionRecord> admin_session(const std::string& hash) = 0;
  virtual bool remove_admin_session(const std::string& hash) = 0;
  // The audit log: append_audit stores one record; audit() the newest `limit` after `after_seq`, oldest first.
  virtual void append_audit(const AuditRecord& record) = 0;
  virtual std::vector<AuditRecord> audit(std::int64_t after_seq, int limit) = 0;
};

// Opens (creating if missing) a SQLite database file, in WAL mode with synchronous=FULL (every commit is on
// disk before the call returns), and applies the numbered migrations of libs/store/sql/ it has not seen.
// Throws StoreError for a file that cannot be opened or has a newer schema than this build knows.
std::unique_ptr<TrialStore> open_sqlite_store(const std::string& path);

// How a store is opened. read_only (a checker such as `tava loadtest --db`, beside a running server): nothing is
// created or migrated, the database must exist at this build's schema version (StoreError otherwise), and
// every write throws StoreError.
enum class Access { read_write, read_only };
std::unique_ptr<TrialStore> open_sqlite_store(const std::string& path, Access access);

// The schema version of this build (the number of the last migration).
int schema_version();

}  // namespace tava::store

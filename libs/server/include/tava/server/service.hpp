// The experiment server's service layer: participants, their step-by-step progress, the per-mission agent
// (a core Session, rebuilt after a restart by replaying the stored inputs), the server-side Latin square, the
// exports of data.md, and the agents of the agent API. No HTTP here: inputs are decoded values (ranges checked
// by the api layer), outputs are JSON documents; problems are thrown as ServiceError / InvalidInput and mapped
// to HTTP status in one place (api.cpp).
//
// Every answer is written to the store (one durable transaction) before the call returns; a repeated answer
// is answered with what was stored and changes nothing. Thread-safe: the calls of one participant (or agent)
// run one at a time, different participants in parallel (the store serializes its own transactions).
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string_view>
#include <unordered_map>
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tava/core/error.hpp"
#include "tava/core/layout.hpp"
#include "tava/core/session.hpp"
#include "tava/server/protect.hpp"
#include "tava/server/protocol.hpp"
#include "tava/report/report.hpp"
#include "tava/store/trial_store.hpp"
#include "tava/study/study.hpp"

namespace tava::server {

using Json = nlohmann::json;

// What went wrong, independent of HTTP (api.cpp maps each to a status code).
enum class Problem {
  unauthorized,       // no or unknown token (or agent key, or a revoked one)
  forbidden,          // a valid token of someone else; an unknown or revoked pilot link
  not_found,          // unknown study, participant, agent, mission or site
  out_of_order,       // an answer for another step / site than the current one
  already_completed,  // a recruitment id that finished the study
  already_enrolled,   // a recruitment id taking part, sent without its platform session id or token
  limit_reached,      // an agent key that has made all the agents it may
  too_many,           // the client's enrolment rate limit (retry after retry_after_s)
  full,               // the study has its max_participants
  unavailable,        // e.g. the report cannot be computed from the data so far
};

class ServiceError : public Error {
 public:
  ServiceError(Problem problem, const std::string& message, int retry_after_s = 0)
      : Error(message, 2), problem_(problem), retry_after_s_(retry_after_s) {}
  [[nodiscard]] Problem problem() const { return problem_; }
  [[nodiscard]] int retry_after_s() const { return retry_after_s_; }  // 0: none

 private:
  Problem problem_;
  int retry_after_s_;
};

// Server-sent events for the admin dashboard: a bounded log of events with sequence numbers. Readers never
// block: they subscribe a callback that is called after every publish (and at close), then take() what is new.
class EventHub {
 public:
  struct Event {
    std::uint64_t id = 0;
    std::string name, data;  // data: one line of JSON
  };
  void publish(const std::string& name, const std::string& data);
  // Events after `cursor` (advanced to the newest); empty optional once closed.
  std::optional<std::vector<Event>> take(std::uint64_t& cursor);
  [[nodiscard]] std::uint64_t head();
  // `notify` is called, without the hub's lock, after each publish and at close, until unsubscribe(id).
  std::uint64_t subscribe(std::function<void()> notify);
  void unsubscribe(std::uint64_t id);
  void close();  // notifies every subscriber; take() is empty from then on (shutdown)

 private:
  void notify_all();
  std::mutex mutex_;
  std::deque<Event> events_;
  std::uint64_t next_ = 1;
  bool closed_ = false;
  std::uint64_t next_subscriber_ = 1;
  std::map<std::uint64_t, std::shared_ptr<std::function<void()>>> subscribers_;
};

// ---- decoded inputs -------------------------------------------------------------------------------------

struct EnrollInput {
  std::map<std::string, std::string> recruitment;  // PROLIFIC_PID, STUDY_ID, SESSION_ID, workerId, assignmentId, hitId
  std::optional<std::string> pilot_code;  // the code of a pilot link (…?pilot=<code>)
  std::string token;   // the Bearer token sent with the enrolment (the browser's stored one), may be empty
  std::string client;  // the client's address (the rate limit)
};
struct DemographicsInput {
  int age = 0;
  std::string gender, department, video_game_frequency, video_game_skill, ai_familiarity;
};
struct MissionStartInput {
  double preference_health = 0.5, initial_trust = 0.5;
};
struct ChoiceInput {
  int action = 0;
  std::optional<double> decision_ms;
};
struct QuestionnaireInput {
  std::vector<double> muir;             // 9, 0..100
  std::vector<int> reliance;            // 6, 1..7
  std::map<std::string, double> tlx;    // mental, temporal, performance, effort, frustration: 0..100
};
struct AgentCreateInput {
  std::string study, strategy, participant;
  double initial_trust = 0.5;
  std::optional<int> sites;                         // default: the study's N
  std::optional<std::vector<double>> prior_threats; // default: the study's prior threat at every site
  std::optional<double> robot_health_weight;        // w^r health; required for "aligned"
};
// An agent key, checked: its credential and caps.
struct AgentKey {
  std::string id, label;
  int max_agents = 0, max_sites = 0;
};
struct CredentialInput {  // a new agent key or pilot link of the admin page
  std::string label;
  std::optional<int> max_agents, max_sites;  // agent keys only
};
struct RecommendInput {
  int site = 0;  // 1-based
  double after_scan = 0.0;
};
struct OutcomeInput {
  int site = 0, action = 0, threat = 0;
  double trust_report = 0.0;
};

// The TLX dimensions, in data.md order.
const std::vector<std::string>& tlx_dimensions();

struct ServiceOptions {
  std::string admin_token;  // empty: a random one
  // Enrolments per client address: `enroll_burst` at once, refilled at `enroll_per_minute` (0: no limit).
  double enroll_per_minute = 30.0;
  int enroll_burst = 30;
  // Agent keys given to `tava serve --agent-key` (besides those of the admin page), with their caps: agents
  // per key, sites per agent (none: the study's N).
  std::vector<std::string> agent_keys;
  int agent_max_agents = 1000;
  std::optional<int> agent_max_sites;
  // The page of /api/admin/report from the exported tables (missions.csv, trials.csv, questionnaires.csv, in
  // memory): libs/report's by default; empty: the report is unavailable. Throws InvalidInput when the data do
  // not allow a report.
  std::function<std::string(const report::Tables& tables)> report = tava::report::report_html;
};

class Service {
 public:
  // Registers the study in the store (InvalidInput if the store holds another definition under its name).
  Service(study::Study study, store::TrialStore& store, ServiceOptions options = {});
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  [[nodiscard]] const std::string& study_id() const;
  [[nodiscard]] study::Devices devices() const { return study_.testbed.devices; }  // [testbed] devices
  [[nodiscard]] const std::string& admin_token() const { return admin_token_; }
  EventHub& events() { return events_; }

  // ---- participants (token = the participant's bearer token) ----
  Json enroll(const std::string& study, const EnrollInput& input);
  Json state(const std::string& token);
  Json consent(const std::string& token, bool accept);
  Json demographics(const std::string& token, const DemographicsInput& input);
  Json instructions(const std::string& token, const std::map<std::string, std::string>& answers);
  Json start_mission(const std::string& token, int mission, const MissionStartInput& input);
  Json site(const std::string& token, int mission, int site);
  Json choice(const std::string& token, int mission, int site, const ChoiceInput& input);
  Json trust(const std::string& token, int mission, int site, double trust_report);
  Json questionnaire(const std::string& token, int mission, const QuestionnaireInput& input);
  Json complete(const std::string& token);

  // ---- admin (token = the admin token) ----
  void require_admin(const std::string& token) const;
  Json admin_participants(const std::string& token);
  Json admin_trust(const std::string& token, const std::string& participant);
  Json admin_exclude(const std::string& token, const std::string& participant, bool excluded);
  // "missions.csv", "trials.csv" or "questionnaires.csv" of data.md; non-excluded participants of one group.
  std::string admin_export(const std::string& token, const std::string& file, bool pilot);
  std::string admin_report(const std::string& token, bool pilot);

  // Agent keys and pilot links (admin). The secret is in the reply of the create call only.
  Json admin_agent_keys(const std::string& token);
  Json admin_create_agent_key(const std::string& token, const CredentialInput& input);
  Json admin_revoke_agent_key(const std::string& token, const std::string& id);
  Json admin_pilot_links(const std::string& token);
  Json admin_create_pilot_link(const std::string& token, const CredentialInput& input);
  Json admin_revoke_pilot_link(const std::string& token, const std::string& id);

  // ---- agent API ----
  // The agent key of "Authorization: Bearer <key>": 401 when missing, unknown or revoked.
  AgentKey authorize_agent_key(const std::string& key);
  Json create_agent(const AgentKey& key, const AgentCreateInput& input);
  Json recommend(const std::string& agent, const std::string& token, const RecommendInput& input);
  Json outcome(const std::string& agent, const std::string& token, const OutcomeInput& input);
  Json agent_state(const std::string& agent, const std::string& token);

 private:
  struct Live;       // the current mission of a participant: Session + records
  struct LiveAgent;  // an agent of the agent API

  struct Slot {  // one participant's (or agent's) lock and live agent
    std::mutex mutex;
    std::unique_ptr<Live> live;
    std::unique_ptr<LiveAgent> agent;
  };
  struct Held {  // a participant's slot, locked, and their record, missions and trials read under the lock
    std::shared_ptr<Slot> slot;
    std::unique_lock<std::mutex> lock;
    store::ParticipantRecord p;
    Position at;  // p.progress, typed
    std::vector<store::MissionRecord> missions;
    std::vector<store::TrialRecord> trials;
  };

  std::string participant_of(const std::string& token);
  void index_token(const std::string& token, const std::string& participant);
  void index_new_participants();  // those enrolled (by any server process) after indexed_seq_
  Held hold(const std::string& token);
  std::shared_ptr<Slot> slot(const std::string& key);
  Live& live_mission(Held& h, int mission);
  struct HeldAgent {  // an agent's slot, locked, and its record and sites read under the lock
    std::shared_ptr<Slot> slot;
    std::unique_lock<std::mutex> lock;
    store::AgentRecord a;
    std::vector<store::AgentSiteRecord> sites;
  };
  HeldAgent hold_agent(const std::string& agent, const std::string& token);
  LiveAgent& live_agent(HeldAgent& h);
  SessionConfig mission_config(Strategy strategy, double preference_health) const;
  Strategy strategy_of(const store::ParticipantRecord& p, int mission) const;
  Json participant_summary(const store::ParticipantRecord& p);
  Json prompt_json(const store::ParticipantRecord& p, int mission, int site, const Prompt& prompt,
                   const std::vector<store::TrialRecord>& trials) const;
  Json outcome_json(const store::TrialRecord& trial, const std::vector<store::TrialRecord>& trials) const;
  // The participant's summary as an admin event; `p` as it is now (e.g. with the progress just stored).
  void publish(const store::ParticipantRecord& p, const Json& extra = {});
  // `p` as the store holds them after a write that moves them to `next`: built here (updated now) when the
  // write was applied, read from the store when it was not.
  store::ParticipantRecord as_stored(const store::ParticipantRecord& p, const Position& next, bool written);
  // Where `answer` (for the mission and site its call names) moves the held participant, from the transition
  // table; out_of_order when it is not the answer of their current step, mission and site.
  Position next_of(const Held& h, Answer answer, int mission = 0, int site = 0) const;
  [[noreturn]] void out_of_order(const store::ParticipantRecord& p, const std::string& wanted) const;
  std::string export_locked(const std::string& file, bool pilot);
  std::string participants_csv(bool pilot);
  // participant id → the median gap between their stored answers (only those with enough answers)
  std::map<std::string, double> answer_gaps();
  Json revoke_credential(const std::string& kind, const std::string& id, const std::string& what);
  Json credential_json(const store::CredentialRecord& c) const;
  Json create_credential(const std::string& kind, const CredentialInput& input, std::string& secret);
  std::optional<store::CredentialRecord> find_credential(const std::string& kind, const std::string& secret);
  std::string pilot_link_of(const std::string& code);

  study::Study study_;
  std::string definition_;
  store::TrialStore& store_;
  ServiceOptions options_;
  std::string admin_token_;
  std::shared_ptr<const Scenario> scenario_;
  ModelConfig model_;
  std::shared_ptr<const WeightBelief> prior_;
  std::string prior_name_;
  std::vector<MissionLayout> layouts_;
  EventHub events_;
  std::mutex slots_mutex_;
  std::map<std::string, std::shared_ptr<Slot>> slots_;  // participant id, or "agent:<id>"
  std::shared_mutex tokens_mutex_;
  std::array<std::uint64_t, 2> token_key_{};
  std::unordered_map<std::uint64_t, std::vector<std::pair<std::string, std::string>>> tokens_;  // siphash → (token, id)
  std::mutex reindex_mutex_;
  std::int64_t indexed_seq_ = 0;  // every participant up to this enrolment number is in tokens_
  std::unique_ptr<RateLimiter> enroll_limiter_;
  std::vector<std::string> command_line_key_hashes_;
};

// The Latin-square row for the next participant: the least-filled row, the lowest index among ties.
int least_filled_row(const std::vector<int>& counts);
// 128 random bits from the system's random device, as 32 hex digits.
std::string random_token();
// Compares two tokens in a time that depends on their lengths only (not on where they differ).
bool tokens_equal(std::string_view a, std::string_view b);

}  // namespace tava::server

// What the service units (participants, admin, agents) take and throw: the decoded inputs of the api layer
// (ranges checked there), the service's options, and ServiceError, whose ErrorCode api.cpp sends with its HTTP
// status.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tava/core/error.hpp"
#include "tava/protocol/protocol.hpp"
#include "tava/report/report.hpp"

namespace tava::server {

// What went wrong: the error codes of the protocol (protocol.hpp, kErrorCodes: each with its HTTP status, which
// api.cpp sends).
using protocol::ErrorCode;

class ServiceError : public Error {
 public:
  ServiceError(ErrorCode code, const std::string& message, int retry_after_s = 0, long ms_left = 0)
      : Error(message, ExitCode::bad_input), code_(code), retry_after_s_(retry_after_s), ms_left_(ms_left) {}
  [[nodiscard]] ErrorCode code() const { return code_; }
  [[nodiscard]] int retry_after_s() const { return retry_after_s_; }  // 0: none
  [[nodiscard]] long ms_left() const { return ms_left_; }             // too_early: ms until the wait ends

 private:
  ErrorCode code_;
  int retry_after_s_;
  long ms_left_;
};

// ---- decoded inputs -------------------------------------------------------------------------------------

struct EnrollInput {
  std::map<std::string, std::string> recruitment;  // PROLIFIC_PID, STUDY_ID, SESSION_ID, workerId, assignmentId, hitId
  std::optional<std::string> pilot_code;           // the code of a pilot link (…?pilot=<code>)
  std::string token;             // the Bearer token sent with the enrolment (the browser's stored one), may be empty
  std::string client;            // the client's address (the rate limit)
  std::string source = "human";  // "loadtest": tava loadtest's (the admin credential was checked)
};
struct MissionStartInput {
  std::vector<double> preference;  // the stated weights, one per objective in the task's order, summing to 1
  double initial_trust = 0.5;
  nlohmann::json questionnaires = nlohmann::json::object();  // the pre-mission ones: {questionnaire id: answers}
};
struct ChoiceInput {
  int action = 0;
  std::optional<double> decision_ms;
};
// The page load an answer comes from: the Tava-Tab header (docs/api.md, "Waits and tabs"); empty: none sent.
struct Tab {
  std::string id;
};
struct AgentCreateInput {
  std::string study, strategy, participant;
  double initial_trust = 0.5;
  std::optional<int> sites;                          // default: the study's N
  std::optional<std::vector<double>> prior_threats;  // default: the study's prior threat at every site
  std::optional<double> robot_health_weight;         // w^r health (2 objectives); it or robot_weights for "aligned"
  std::optional<std::vector<double>> robot_weights;  // w^r, one per objective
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
  // The server clock of the real waits and the time-outs (ms since the Unix epoch); empty: the system clock.
  // Tests set it to move time on.
  std::function<std::int64_t()> clock_ms;
  // false: a reader of the database that is not the server (tava export) times nobody out (the served study's
  // timeout_min is not in the stored definition); the statuses are then as the server last stored them.
  bool time_outs = true;
  [[nodiscard]] std::int64_t now_ms() const;
  void validate() const;  // InvalidInput naming the option, the value and its range
};

// The Latin-square row for the next participant: the least-filled row, the lowest index among ties.
int least_filled_row(const std::vector<int>& counts);

}  // namespace tava::server

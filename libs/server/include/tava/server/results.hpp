// What the service units (participants, admin, agents, credentials) return: typed values, encoded as the
// replies of docs/api.md by encode.hpp (called by api.cpp) and nowhere else. `repeated`: the call repeated an
// answer already stored (the reply says so; nothing changed).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tava/protocol/protocol.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/questionnaire.hpp"
#include "tava/study/task.hpp"

namespace tava::server {

// The protocol's types (Step, Answer, Position, …) by their own names in the server.
using namespace protocol;

// ---- participants -------------------------------------------------------------------------------------

struct EnrollResult {
  std::string token, participant;
  Step state = Step::consent;
  bool resumed = false;
  std::string tab{};  // this page load's tab id (the Tava-Tab of its answers)
};

// Objective id → an amount in its unit, in the task's order.
using Amounts = std::vector<std::pair<std::string, double>>;

struct SearchTimes {  // s per search: alone, with the armored robot
  double alone = 0.0, armored = 0.0;
};

// A site as the participant sees it before choosing (GET /api/missions/:m/sites/:i).
struct SitePrompt {
  int mission = 0, site = 0, sites = 0;
  double after_scan = 0.0;
  int recommendation = 0;
  SearchTimes search_time_s;
  // The world's health left and time spent before the site (tasks with a health / time objective).
  std::optional<double> health, time_s;
  std::vector<std::pair<double, double>> route;  // the town map's route, in [0, 1]²
  int current = 0;                               // the site on the route
  // Per objective in the task's order, before the site: the amount left ("bar"), the amount used ("clock").
  Amounts world;
};

// What a site's choice cost in the world.
struct SiteOutcome {
  int threat = 0;
  std::optional<double> health, time_s, health_lost, time_taken_s;  // as in SitePrompt
  Amounts world;                                                    // after the site, as SitePrompt::world
  Amounts cost;  // what the site cost each objective in the world (its unit)
};

// A site chosen but not yet reported (GET /api/state at the trust step).
struct ChosenSite {
  SiteOutcome outcome;
  int site = 0;
  double after_scan = 0.0;
  int recommendation = 0, action = 0;
  long wait_ms_left = 0;  // of the chosen action's real wait (server clock); 0: over
};

// The mission just finished (GET /api/state at the questionnaire step), as stored with its last trust report:
// missions.csv's end_<id> and performance (model.md §7), and the sites where a threat was present.
struct MissionEnd {
  int sites = 0, threats = 0;
  Amounts end;  // the amount left of each objective; a clock's amount used
  double performance = 0.0;
};

struct MissionInfo {
  int position = 0, sites = 0;
  std::uint64_t layout_seed = 0;
};

struct ComprehensionItem {
  std::string id, question;
  std::vector<std::string> options;
};

// The study as the pages show it.
struct TestbedConfig {
  std::string consent_text, instructions_text, debrief_text;
  std::vector<ComprehensionItem> comprehension;
  int sites = 0, missions = 0;
  double start_health = 0.0, health_loss = 0.0;
  SearchTimes search_time_s;
  double trust_slider_step = 0.0;
  long robot_ms = 0, search_ms = 0;  // the waits shown
  bool has_completion_url = false;
  std::string contact{}, institution{}, ethics_approval{};  // [testbed]: who runs the study ("" = not given)
  study::Task task;  // the study's objectives and actions, in its order (action index = position)
};

// A questionnaire of the study as the page renders it: the definition and the order this participant sees its
// items in (study::item_order).
struct ShownQuestionnaire {
  const study::Questionnaire* definition = nullptr;
  std::vector<int> order;
};

struct StateResult {
  std::string participant, study;
  Step step = Step::consent;
  int mission = 0, site = 0;
  bool pilot = false;
  std::vector<MissionInfo> missions;
  TestbedConfig config;
  // current: the site's prompt (step site), the chosen site (step trust), the redirect (step done), else none
  std::optional<SitePrompt> prompt;
  std::optional<ChosenSite> chosen;
  bool done = false;                               // at an end: done (completion_code) or declined (screened_out_code)
  std::optional<std::string> redirect_url;         // at an end; none: the study has no completion URL
  std::optional<std::string> completion_code{};    // at an end: that end's code; none: the study has none
  bool screened_out = false;                       // declined by the comprehension limit, not by the consent
  std::optional<double> last_trust_report;         // steps site and trust
  Amounts preference;                              // steps site and trust: the mission's stated weights
  std::optional<double> preference_health;         // with it, for tasks of 2 objectives
  std::vector<ShownQuestionnaire> questionnaires;  // every questionnaire of the study, orders for `mission`
  std::optional<std::string> tab{};                // ?resume=1: this page load's new tab id
  std::optional<MissionEnd> mission_end{};         // step questionnaire: the mission just finished
};

struct ConsentResult {
  bool accept = false;
  Step step = Step::consent;
  bool repeated = false;
  // Declined: the completion URL with the screened-out code, and that code ([testbed] screened_out_code);
  // none when the study has none.
  std::optional<std::string> redirect_url{}, completion_code{};
};

struct StepResult {  // demographics
  Step step = Step::consent;
  bool repeated = false;
};

struct InstructionsResult {
  bool correct = false;
  std::vector<std::string> wrong;  // question ids
  Step step = Step::consent;
  std::optional<int> mission;  // when accepted now
  bool repeated = false;
  // Screened out (step declined: the last of [testbed] comprehension_attempts was wrong): the completion URL with
  // the screened-out code and that code, as a declined consent's; none when the study has none.
  std::optional<std::string> redirect_url{}, completion_code{};
};

struct MissionStartResult {
  int mission = 0, sites = 0;
  std::optional<double> preference_health;  // tasks of 2 objectives: the first one's weight
  double initial_trust = 0.0;
  Step step = Step::consent;
  std::optional<int> site;  // when started now
  bool repeated = false;
  Amounts preference;  // the stated weights by objective id
};

struct ChoiceResult {
  SiteOutcome outcome;
  int action = 0;
  std::optional<Step> step;  // when chosen now
  bool repeated = false;
  long wait_ms = 0, wait_ms_left = 0;  // the chosen action's real wait and what is left of it (server clock)
};

struct TrustResult {
  Step next = Step::consent;
  double trust_report = 0.0;
  Step step = Step::consent;
  bool repeated = false;
};

struct QuestionnaireResult {
  Step next = Step::consent, step = Step::consent;
  bool repeated = false;
};

struct EventsResult {  // POST /api/events
  std::size_t stored = 0;
};

struct CompleteResult {
  std::optional<std::string> redirect_url;  // none: the study has no completion URL
  Step step = Step::consent;
  bool repeated = false;
  std::optional<std::string> completion_code{};  // [testbed] completion_code; none: the study has none
};

// ---- admin --------------------------------------------------------------------------------------------

// A participant as the admin page lists them (and the admin events carry them).
struct ParticipantSummary {
  std::string id;
  std::map<std::string, std::string> recruitment;
  bool pilot = false, excluded = false;
  Step step = Step::consent;
  int mission = 0, site = 0, latin_row = 0;
  std::vector<std::string> condition_order;  // the strategies by mission
  std::string started, updated;
  std::string status = "active";  // active | completed | declined | timed_out (participant_status)
  std::string source = "human";   // human | loadtest
};

// The trial of an admin event: a trust report just stored.
struct TrialEvent {
  int mission = 0, site = 0;
  std::string strategy;
  double trust_report = 0.0, trust_estimate = 0.0;
};

// An admin event "participant".
struct ParticipantEvent {
  ParticipantSummary participant;
  std::optional<TrialEvent> trial;
};

struct ListedParticipant {
  ParticipantSummary summary;
  std::optional<double> median_answer_gap_ms{}, median_decision_ms{};
  bool flag_fast = false;  // median_decision_ms below the study's fast_answer_ms
  int tab_conflicts = 0;
  std::string device;  // of the page's first load event; "" = none yet
  double hidden_s = 0.0;
  int reloads = 0;
  bool flag_hidden = false;
};

struct ParticipantList {
  std::string study;
  int sites = 0, fast_answer_ms = 0;
  double flag_hidden_s = 0.0;
  std::vector<ListedParticipant> participants;
};

struct TrustSite {
  int site = 0;
  double trust_report = 0.0, trust_estimate = 0.0;
  std::optional<double> health_weight_estimate;  // the paper's task
  std::vector<double> weight_estimates;          // in the task's objective order
};
struct TrustMission {
  int mission = 0;
  std::string strategy;
  double initial_trust = 0.0;
  std::vector<TrustSite> sites;
};
struct TrustHistory {
  std::string participant;
  std::vector<TrustMission> missions;
};

// An agent key or pilot link for the admin page.
struct CredentialView {
  std::string id, label, origin, created;
  std::optional<std::string> revoked;
  bool agent_key = false;
  std::int64_t uses = 0;                  // agents made (agent keys), participants enrolled (pilot links)
  int max_agents = 0, max_sites = 0;      // agent keys
  std::optional<bool> active;             // agent keys
  std::optional<std::string> key;         // a new agent key's secret
  std::optional<std::string> code, link;  // a new pilot link's secret
};
struct CredentialList {
  std::string study;
  bool agent_keys = false;  // else pilot links
  std::vector<CredentialView> credentials;
};

// ---- agents -------------------------------------------------------------------------------------------

struct AgentCreated {
  std::string agent_id, token;
  int sites = 0;
  std::string strategy, study;
};

struct AgentPrompt {
  int site = 0, sites = 0;  // site: 1-based
  double after_scan = 0.0;
  int recommendation = 0;
  std::vector<double> q;
  double trust_estimate = 0.0;
  bool repeated = false;
  std::string recommendation_id;         // the recommended action's id
  std::vector<double> weight_estimates;  // the posterior mean before the site, in the task's objective order
};

// A site's outcome: the `record` columns of its trials.csv row (study/dataset.hpp) and the reported values.
struct AgentOutcome {
  study::TrialRow record;  // its record columns
  bool belief_updated = false;
  int site = 0;
  double after_scan = 0.0;
  int recommendation = 0, action = 0, threat = 0;
  double trust_report = 0.0;
  bool finished = false;
  bool repeated = false;
  std::string recommendation_id;         // the recommended action's id
  std::vector<double> weight_estimates;  // the posterior mean after the site, in the task's objective order
  study::Schema schema;                  // the study's: the record's column names
};

// A site's outcome as the store keeps it, with the recommendation made for it.
struct AgentSite {
  AgentOutcome outcome;
  AgentPrompt prompt;
};

struct AgentState {
  std::string agent_id, study, participant, strategy;
  double initial_trust = 0.0;
  int sites = 0;
  std::optional<int> site;  // none when finished
  bool finished = false;
  std::vector<AgentSite> records;
};

}  // namespace tava::server

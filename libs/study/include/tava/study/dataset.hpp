// The study data schema of data.md: one schema for simulated and real participants. The simulator and the
// experiment server write these rows; the report reads them. Columns may only be added at the end.
//
// Each row type has one column table (`columns(Row{})`): its CSV header, CSV line and JSON (`to_json`,
// `from_json`) are all derived from it, so a new column is one entry there. The columns marked `record` are
// the ones the experiment server stores per trial (the model's values after a site) and per mission (the
// measures), under the column name; their JSON is the stored text, so their names may never change.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "tava/core/scenario.hpp"
#include "tava/core/session.hpp"

namespace tava::study {

// The objective columns of a study's files (data.md, "Scenarios beyond the paper"). The paper's objectives
// (health, time) keep data.md's names (preference_health, end_health, time_used_s, …); any other task has one
// column per objective, named after its id (preference_<id>, end_<id>, …).
class Schema {
 public:
  Schema() = default;  // the paper's
  explicit Schema(const Scenario& scenario);
  explicit Schema(std::vector<std::string> objectives);
  [[nodiscard]] const std::vector<std::string>& objectives() const { return objectives_; }
  [[nodiscard]] bool paper() const;
  // Whether objective k's world columns (PerObjective::end, ::amount) hold the amount used rather than the amount
  // left: only the paper's time (time_used_s, time_s), the one rule of the data and the report.
  [[nodiscard]] bool reports_used(std::size_t k) const { return paper() && k == 1; }

 private:
  std::vector<std::string> objectives_{"health", "time"};
};

// Which per-objective values a column holds; each expands to one column per objective (the paper's: data.md's).
enum class PerObjective {
  none,
  preference,        // preference_<id>: the stated weights (paper: preference_health only)
  end,               // end_<id>: the amount left after the mission (paper: end_health, time_used_s = time used)
  estimated_weight,  // estimated_<id>_weight: the robot's posterior mean (paper: estimated_health_weight)
  true_weight,       // true_<id>_weight: the simulated participant's (paper: true_health_weight)
  weight_estimate,   // trials: <id>_weight_estimate (paper: health_weight_estimate)
  amount,            // trials: <id>, the amount left after the site (paper: health, time_s = time used)
};

struct MissionRow {
  std::string study, participant, source;  // source: "simulated" or "human"
  int mission = 0;                         // position in the participant's order, 1-based
  std::string strategy, prior;
  unsigned long long layout_seed = 0;
  int sites = 0;
  Weights preference;  // the pre-mission preference, one weight per objective
  double initial_trust = 0.0, average_trust = 0.0, end_trust = 0.0;
  int agreements = 0;
  std::vector<double> end_amounts;  // per objective, PerObjective::end
  double performance = 0.0;
  std::optional<double> muir_trust, reliance_intentions, workload;  // humans only
  Weights estimated_weights;
  Weights true_weights;              // simulated only; empty for humans
  std::optional<int> study_version;  // humans: the version of the study's texts they saw; empty when simulated
  // Added columns (after data.md's): the simulated participant's true trust parameters and rationality.
  std::optional<double> true_alpha0, true_beta0, true_v_s, true_v_f, true_kappa;
  bool operator==(const MissionRow&) const = default;
};

struct TrialRow {
  std::string study, participant, source;
  int mission = 0;
  std::string strategy;
  int site = 0;  // 1-based
  double prior_threat = 0.0, after_scan = 0.0;
  int threat = 0, recommendation = 0, action = 0, agreed = 0, success = 0;
  double trust_report = 0.0, trust_estimate = 0.0;
  Weights weight_estimates;  // posterior mean after the site
  double alpha0 = 0.0, beta0 = 0.0, v_s = 0.0, v_f = 0.0;
  std::vector<double> amounts;        // per objective, PerObjective::amount
  std::optional<double> decision_ms;  // humans only
  // Added column: whether the trust refit after this site reached the bounded maximum.
  int trust_fit_converged = 1;
  // Added columns, real participants only (empty when simulated; docs/data.md): page loads during the site,
  // whether one came during the chosen action's real wait (0/1), and the time the page was hidden (ms).
  std::optional<int> reloads{}, wait_interrupted{};
  std::optional<double> hidden_ms{};
  bool operator==(const TrialRow&) const = default;
};

// One answer of questionnaires.csv (an item of the demographics, the preference slider, Muir, reliance, TLX).
struct QuestionnaireRow {
  std::string study, participant;
  std::optional<int> mission;  // none for the answers before the missions (demographics)
  std::string strategy;        // the mission's strategy; empty without a mission
  std::string instrument, item, response;
  std::optional<int> position;  // added column: the 1-based place the item was shown at in its questionnaire
  bool operator==(const QuestionnaireRow&) const = default;
};

// One participant of participants.csv (data.md, "files added by the study instrument"; docs/data.md), as the
// server exports it.
struct ParticipantRow {
  std::string study, participant, source, recruitment_platform;
  int pilot = 0, excluded = 0;
  std::string status;                    // active | completed | declined | timed_out
  std::string started_at, completed_at;  // UTC as stored; completed_at empty until the study is completed
  std::string device;                    // desktop | phone | tablet (the page's first load event); empty: none
  std::optional<int> viewport_width, viewport_height;  // CSS px, of that load event
  int flag_fast = 0;
  double hidden_s = 0.0;  // total time the page was hidden (s; the page's visible events)
  int reloads = 0;        // reload events (docs/data.md)
  int flag_hidden = 0;    // hidden_s above the study's [testbed] flag_hidden_s (never when it is 0)
  // The medians over the participant's choices of decision_ms (what flag_fast compares with [testbed]
  // fast_answer_ms) and of the gap between consecutive stored answers (ms; empty: no choice yet), and the answers
  // refused because they came from an older tab.
  std::optional<double> median_decision_ms{}, median_answer_gap_ms{};
  int tab_conflicts = 0;
  int study_version = 1;  // the version of the study's texts they enrolled with (docs/api.md, "Studies")
  bool operator==(const ParticipantRow&) const = default;
};

// One event of events.csv (data.md, "files added by the study instrument"; docs/data.md).
struct EventRow {
  std::string study, participant;
  std::string at;                    // server clock, UTC ISO 8601 with milliseconds
  std::optional<double> client_ms;   // the page's clock: ms since it loaded; empty: a server event
  std::optional<int> mission, site;  // empty outside a mission (site: outside a site)
  std::string event, detail;         // detail: JSON text
  bool operator==(const EventRow&) const = default;
};

// A column's codebook entry (codebook.hpp: docs/data.md and every datapackage.json are made from it). The
// Table Schema type follows from the member (text: string, int: integer, double: number) unless `type` says
// otherwise; a non-optional number is required. In a per-objective column's description "<objective>" stands
// for the objective's id.
struct ColumnDoc {
  std::string_view description;
  std::string_view unit{};                     // "s", "ms", "CSS px", …; empty: none
  std::optional<double> minimum{}, maximum{};  // the accepted range; none: unbounded
  std::string_view values{};                   // the allowed values, '|'-separated; empty: any
  std::string_view type{};                     // "datetime", "object" (JSON text); empty: from the member
  bool may_be_empty = false;                   // a text that may be empty (other types: when optional)
};

// A column of a row type: its name (CSV header, JSON key), member and codebook entry. A per-objective column
// (a vector member) is one column per objective, named by column_names.
template <class Row>
struct Column {
  using Member = std::variant<std::string Row::*, int Row::*, unsigned long long Row::*, double Row::*,
                              std::optional<double> Row::*, std::optional<int> Row::*, std::vector<double> Row::*>;
  std::string_view name;  // per-objective: the general pattern, e.g. "preference_<objective>"
  Member member;
  ColumnDoc doc;
  bool record = false;  // stored by the experiment server in its per-trial / per-mission JSON
  PerObjective per = PerObjective::none;
};
// The names of a per-objective column's columns (the paper's may be fewer than the objectives: the weights of
// the paper's files name only health's, time's being 1 − it).
std::vector<std::string> column_names(PerObjective per, const Schema& schema);
// Every column name of a row type's file under a schema, in order (without a study's questionnaire columns).
std::vector<std::string> mission_column_names(const Schema& schema);
std::vector<std::string> trial_column_names(const Schema& schema);
const std::vector<Column<MissionRow>>& columns(const MissionRow&);
const std::vector<Column<TrialRow>>& columns(const TrialRow&);
const std::vector<Column<QuestionnaireRow>>& columns(const QuestionnaireRow&);
const std::vector<Column<ParticipantRow>>& columns(const ParticipantRow&);
const std::vector<Column<EventRow>>& columns(const EventRow&);

const std::string& missions_header();  // the paper's; one line, with '\n'
const std::string& trials_header();
const std::string& questionnaires_header();
const std::string& participants_header();
const std::string& events_header();
void append_csv(std::string& out, const MissionRow& row);  // the paper's schema; one line, with '\n'
void append_csv(std::string& out, const TrialRow& row);
std::string trials_header(const Schema& schema);
void append_csv(std::string& out, const TrialRow& row, const Schema& schema);
void append_csv(std::string& out, const QuestionnaireRow& row);
void append_csv(std::string& out, const ParticipantRow& row);
void append_csv(std::string& out, const EventRow& row);

// With a study's own columns (its questionnaires' items and scores, docs/data.md): their names in the header and
// one row's cells (same order, "" = empty). missions.csv has them at the end, participants.csv before its
// data-quality flags (flag_fast, …).
std::string missions_header(const Schema& schema, const std::vector<std::string>& extra = {});
std::string participants_header(const std::vector<std::string>& extra);
void append_csv(std::string& out, const MissionRow& row, const Schema& schema,
                const std::vector<std::string>& extra = {});
void append_csv(std::string& out, const ParticipantRow& row, const std::vector<std::string>& extra);

// Which columns a row's JSON holds: every column, or those marked `record` (the server's stored JSON).
enum class Fields { all, record };
// The row as a JSON object keyed by column name; an absent optional is left out.
nlohmann::json to_json(const MissionRow& row, Fields fields = Fields::all, const Schema& schema = {});
nlohmann::json to_json(const TrialRow& row, Fields fields = Fields::all, const Schema& schema = {});
nlohmann::json to_json(const QuestionnaireRow& row, Fields fields = Fields::all);
nlohmann::json to_json(const ParticipantRow& row, Fields fields = Fields::all);
nlohmann::json to_json(const EventRow& row, Fields fields = Fields::all);
// Reads those columns of `json` into `row`: a non-optional one is required (nlohmann::json::out_of_range
// when missing), an absent optional is reset; other keys and columns are left alone.
void from_json(const nlohmann::json& json, MissionRow& row, Fields fields = Fields::all, const Schema& schema = {});
void from_json(const nlohmann::json& json, TrialRow& row, Fields fields = Fields::all, const Schema& schema = {});
void from_json(const nlohmann::json& json, QuestionnaireRow& row, Fields fields = Fields::all);
void from_json(const nlohmann::json& json, ParticipantRow& row, Fields fields = Fields::all);
void from_json(const nlohmann::json& json, EventRow& row, Fields fields = Fields::all);

// Builds the rows of one mission from a Session's records, with the per-objective values of Schema(scenario).
// The identification fields (study, participant, …) come from `identity`.
TrialRow trial_row(const MissionRow& identity, const Scenario& scenario, const SiteRecord& record);
// Fills the measures of `row` (average trust … estimated weight) from the records (model.md §7); the
// performance is weighted by row.preference (m weights).
void fill_measures(MissionRow& row, const Scenario& scenario, const std::vector<SiteRecord>& records);

// Number formatting of the CSVs: up to 10 significant digits, '.' decimal, no exponent for ordinary values.
void append_number(std::string& out, double value);
// A text cell: stats::csv_field (RFC 4180 quoting where needed, formulas neutralised).
void append_field(std::string& out, const std::string& text);

}  // namespace tava::study

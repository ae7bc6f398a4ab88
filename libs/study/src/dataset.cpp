#include "tava/study/dataset.hpp"

#include <charconv>
#include <cmath>
#include <type_traits>

#include "tava/stats/csv.hpp"

namespace tava::study {

void append_number(std::string& out, double value) {
  char buf[64];
  if (value == 0.0) value = 0.0;  // no "-0"
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, 10);
  out.append(buf, end);
}

void append_field(std::string& out, const std::string& text) {
  out += stats::csv_field(text);  // quoted, and formulas neutralised, as every CSV of tava
}

Schema::Schema(const Scenario& scenario) {
  objectives_.clear();
  for (const auto& o : scenario.objectives()) objectives_.push_back(o.name);
}

Schema::Schema(std::vector<std::string> objectives) : objectives_(std::move(objectives)) {}

bool Schema::paper() const {
  return objectives_.size() == 2 && objectives_[0] == "health" && objectives_[1] == "time";
}

std::vector<std::string> column_names(PerObjective per, const Schema& schema) {
  if (schema.paper()) {
    switch (per) {
      case PerObjective::none:
        return {};
      case PerObjective::preference:
        return {"preference_health"};
      case PerObjective::end:
        return {"end_health", "time_used_s"};
      case PerObjective::estimated_weight:
        return {"estimated_health_weight"};
      case PerObjective::true_weight:
        return {"true_health_weight"};
      case PerObjective::weight_estimate:
        return {"health_weight_estimate"};
      case PerObjective::amount:
        return {"health", "time_s"};
    }
  }
  std::vector<std::string> out;
  for (const auto& id : schema.objectives()) {
    switch (per) {
      case PerObjective::none:
        break;
      case PerObjective::preference:
        out.push_back("preference_" + id);
        break;
      case PerObjective::end:
        out.push_back("end_" + id);
        break;
      case PerObjective::estimated_weight:
        out.push_back("estimated_" + id + "_weight");
        break;
      case PerObjective::true_weight:
        out.push_back("true_" + id + "_weight");
        break;
      case PerObjective::weight_estimate:
        out.push_back(id + "_weight_estimate");
        break;
      case PerObjective::amount:
        out.push_back(id);
        break;
    }
  }
  return out;
}

// The column tables: every column of missions.csv, trials.csv, questionnaires.csv, participants.csv and
// events.csv with its codebook entry (data.md; docs/data.md is generated from these, `tava codebook`).
constexpr std::string_view kZeroOne = "0|1";

const std::vector<Column<MissionRow>>& columns(const MissionRow&) {
  using R = MissionRow;
  static const std::vector<Column<R>> table{
      {"study", &R::study, {"the study's name (the study file's `name`)"}},
      {"participant", &R::participant, {"the participant's id (simulated: `sim-000001`, …; real: `p00001`, …)"}},
      {"source", &R::source, {"who took part", "", {}, {}, "simulated|human|pilot|loadtest"}},
      {"mission", &R::mission, {"the mission's position in the participant's order, 1-based", "", 1, {}}},
      {"strategy",
       &R::strategy,
       {"the robot's strategy in this mission (`non-learner`, `non-adaptive-learner`, `adaptive-learner`, `aligned`, "
        "…)"}},
      {"prior",
       &R::prior,
       {"the robot's prior over the weights: `informed`, `uniform`, a prior file's name, or `stated-preference` (the "
        "aligned robot)"}},
      {"layout_seed", &R::layout_seed, {"the seed of the mission's layout (threats and scans)", "", 0, {}}},
      {"sites", &R::sites, {"the number of sites N of the mission", "", 1, {}}, true},
      {"preference_<objective>",
       &R::preference,
       {"the stated pre-mission preference: the weight of <objective> (the slider for two objectives; points / 100 for "
        "more)",
        "", 0, 1},
       false,
       PerObjective::preference},
      {"initial_trust", &R::initial_trust, {"the pre-mission trust report", "", 0, 1}},
      {"average_trust", &R::average_trust, {"the mean of the post-site trust reports", "", 0, 1}, true},
      {"end_trust", &R::end_trust, {"the last post-site trust report", "", 0, 1}, true},
      {"agreements", &R::agreements, {"the sites where the participant followed the recommendation", "", 0, {}}, true},
      {"end_<objective>",
       &R::end_amounts,
       {"the world's amount of <objective> left after the mission: budget − spent"},
       true,
       PerObjective::end},
      {"performance",
       &R::performance,
       {"the performance score Σ_k preference_k · (100 − 100 · spent_k / budget_k) (model.md §7)", "", {}, 100},
       true},
      {"muir_trust",
       &R::muir_trust,
       {"the mean of the 9 Muir trust items (empty for simulated participants)", "", 0, 100},
       true},
      {"reliance_intentions",
       &R::reliance_intentions,
       {"the mean of the 6 reliance-intention items (empty for simulated participants)", "", 1, 7},
       true},
      {"workload",
       &R::workload,
       {"the mean NASA-TLX over 5 dimensions, performance reverse-coded (empty for simulated participants)", "", 0,
        100},
       true},
      {"estimated_<objective>_weight",
       &R::estimated_weights,
       {"the robot's posterior-mean weight of <objective> after the last site", "", 0, 1},
       true,
       PerObjective::estimated_weight},
      {"true_<objective>_weight",
       &R::true_weights,
       {"the simulated participant's true weight of <objective> (empty for humans)", "", 0, 1},
       false,
       PerObjective::true_weight},
      {"study_version",
       &R::study_version,
       {"the version of the study's participant-facing texts the participant enrolled with (1, 2, …; a later version "
        "differs in texts only, docs/api.md \"Studies\"; empty for simulated participants)",
        "",
        1,
        {}}},
      {"true_alpha0",
       &R::true_alpha0,
       {"the simulated participant's true trust parameter α0 (model.md §3: the Beta's α before any interaction; empty "
        "for humans)",
        "",
        0,
        {}}},
      {"true_beta0",
       &R::true_beta0,
       {"the simulated participant's true trust parameter β0 (model.md §3: the Beta's β before any interaction; empty "
        "for humans)",
        "",
        0,
        {}}},
      {"true_v_s",
       &R::true_v_s,
       {"the simulated participant's true trust gain per robot success v_s (model.md §3: α_i = α0 + v_s·S_i; empty for "
        "humans)",
        "",
        0,
        {}}},
      {"true_v_f",
       &R::true_v_f,
       {"the simulated participant's true trust loss per robot failure v_f (model.md §3: β_i = β0 + v_f·F_i; empty for "
        "humans)",
        "",
        0,
        {}}},
      {"true_kappa",
       &R::true_kappa,
       {"the simulated participant's own rationality κ when not following (docs/population.md; 0: uniform choice; "
        "empty for humans)",
        "",
        0,
        {}}},
  };
  return table;
}

const std::vector<Column<TrialRow>>& columns(const TrialRow&) {
  using R = TrialRow;
  static const std::vector<Column<R>> table{
      {"study", &R::study, {"the study's name"}},
      {"participant", &R::participant, {"the participant's id"}},
      {"source", &R::source, {"who took part", "", {}, {}, "simulated|human|pilot|loadtest"}},
      {"mission", &R::mission, {"the mission's position in the participant's order, 1-based", "", 1, {}}},
      {"strategy", &R::strategy, {"the robot's strategy in this mission"}},
      {"site", &R::site, {"the site, 1..N", "", 1, {}}},
      {"prior_threat", &R::prior_threat, {"the prior probability of a threat at the site", "", 0, 1}, true},
      {"after_scan", &R::after_scan, {"the threat probability after the drone's scan, shown to both", "", 0, 1}},
      {"threat", &R::threat, {"whether the site held a threat", "", 0, 1, kZeroOne}},
      {"recommendation",
       &R::recommendation,
       {"the robot's recommended action (index into the study's actions; paper: 0 alone, 1 armored robot)", "", 0, {}}},
      {"action", &R::action, {"the participant's action (index as recommendation)", "", 0, {}}},
      {"agreed", &R::agreed, {"the participant followed the recommendation", "", 0, 1, kZeroOne}, true},
      {"success", &R::success, {"the robot's performance p_j at the site (model.md §3)", "", 0, 1, kZeroOne}, true},
      {"trust_report", &R::trust_report, {"the participant's trust report after the site", "", 0, 1}},
      {"trust_estimate", &R::trust_estimate, {"the robot's Beta-mean trust estimate after the update", "", 0, 1}, true},
      {"<objective>_weight_estimate",
       &R::weight_estimates,
       {"the robot's posterior-mean weight of <objective> after the site", "", 0, 1},
       true,
       PerObjective::weight_estimate},
      {"alpha0",
       &R::alpha0,
       {"the robot's estimate of α0 after the site (model.md §3, bounds 1..200)", "", 1, 200},
       true},
      {"beta0",
       &R::beta0,
       {"the robot's estimate of β0 after the site (model.md §3, bounds 1..200)", "", 1, 200},
       true},
      {"v_s",
       &R::v_s,
       {"the robot's estimate of v_s after the site (model.md §3, bounds 0.1..200)", "", 0.1, 200},
       true},
      {"v_f",
       &R::v_f,
       {"the robot's estimate of v_f after the site (model.md §3, bounds 0.1..200)", "", 0.1, 200},
       true},
      {"<objective>",
       &R::amounts,
       {"the world's amount of <objective> left after the site"},
       true,
       PerObjective::amount},
      {"decision_ms",
       &R::decision_ms,
       {"the page's time from the site's prompt to the choice (empty when simulated)", "ms", 0, {}}},
      {"trust_fit_converged",
       &R::trust_fit_converged,
       {"the refit of θ after this site reached the bounded maximum (projected-gradient norm below 1e-6 or the "
        "optimizer's proven optimum, model.md §3); 0: it stopped at its iteration limit",
        "", 0, 1, kZeroOne},
       true},
      {"reloads",
       &R::reloads,
       {"page loads during the site: `tab_opened` events at its mission and site (empty when simulated)", "", 0, {}}},
      {"wait_interrupted",
       &R::wait_interrupted,
       {"a page load or take-over came during the chosen action's real wait (`wait_ms_left` > 0 in its event); empty "
        "when simulated",
        "", 0, 1, kZeroOne}},
      {"hidden_ms",
       &R::hidden_ms,
       {"the time the page was hidden during the site: the `hidden_ms` of the page's `visible` events at its mission "
        "and site (empty when simulated)",
        "ms",
        0,
        {}}},
  };
  return table;
}

const std::vector<Column<QuestionnaireRow>>& columns(const QuestionnaireRow&) {
  using R = QuestionnaireRow;
  static const std::vector<Column<R>> table{
      {"study", &R::study, {"the study's name"}},
      {"participant", &R::participant, {"the participant's id"}},
      {"mission",
       &R::mission,
       {"the mission's position (1-based); empty for the answers before the missions", "", 1, {}}},
      {"strategy", &R::strategy, {"the mission's strategy; empty without a mission", "", {}, {}, {}, {}, true}},
      {"instrument",
       &R::instrument,
       {"the questionnaire's id (`muir`, `reliance`, `tlx`, `preference`, `demographics`, or the study file's)"}},
      {"item", &R::item, {"the item's stable id"}},
      {"response", &R::response, {"the answer as given (numbers in the CSVs' format)", "", {}, {}, {}, {}, true}},
      {"position",
       &R::position,
       {"the 1-based place the item was shown at in its questionnaire (empty for the preference slider)", "", 1, {}}},
  };
  return table;
}

const std::vector<Column<ParticipantRow>>& columns(const ParticipantRow&) {
  using R = ParticipantRow;
  static const std::vector<Column<R>> table{
      {"study", &R::study, {"the study's name"}},
      {"participant", &R::participant, {"the participant's id (`p00001`, …)"}},
      {"source",
       &R::source,
       {"who took part: `human`, `pilot` (a pilot participant) or `loadtest` (`tava loadtest`; exported only with "
        "`?include=loadtest`)",
        "",
        {},
        {},
        "human|pilot|loadtest"}},
      {"recruitment_platform",
       &R::recruitment_platform,
       {"the recruitment platform; empty: no recruitment id", "", {}, {}, "prolific|mturk", {}, true}},
      {"pilot", &R::pilot, {"a pilot participant (a pilot link, or `[testbed] pilot = true`)", "", 0, 1, kZeroOne}},
      {"excluded",
       &R::excluded,
       {"excluded on the admin page (their rows are left out of the other exports)", "", 0, 1, kZeroOne}},
      {"status",
       &R::status,
       {"`timed_out`: silent longer than `[testbed] timeout_min` (their Latin-square row and place were given to "
        "the next enrolment; docs/api.md \"Time-outs\"); `declined`: declined the consent; `completed`: `POST "
        "/api/complete` stored; `active`: none of these yet",
        "",
        {},
        {},
        "active|completed|declined|timed_out"}},
      {"started_at", &R::started_at, {"the enrolment (UTC, server clock)", "", {}, {}, {}, "datetime"}},
      {"completed_at",
       &R::completed_at,
       {"the completion (`POST /api/complete`; UTC, server clock); empty until then",
        "",
        {},
        {},
        {},
        "datetime",
        true}},
      {"device",
       &R::device,
       {"the device as the page classified it at its first load (below); empty: the page never reported",
        "",
        {},
        {},
        "desktop|phone|tablet",
        {},
        true}},
      {"viewport_width",
       &R::viewport_width,
       {"the window's inner width at that load; empty likewise", "CSS px", 0, {}}},
      {"viewport_height",
       &R::viewport_height,
       {"the window's inner height at that load; empty likewise", "CSS px", 0, {}}},
      {"flag_fast",
       &R::flag_fast,
       {"`median_decision_ms` is below `[testbed] fast_answer_ms` (a scripted run; docs/api.md, Security); 0 until 5 "
        "choices carry a `decision_ms`",
        "", 0, 1, kZeroOne}},
      {"hidden_s",
       &R::hidden_s,
       {"the time the page was hidden in all: the sum of the `hidden_ms` of the participant's `visible` events, / 1000",
        "s",
        0,
        {}}},
      {"reloads",
       &R::reloads,
       {"page loads that resumed the participant: their `tab_opened` events (and the `reload` events stored before "
        "migration 007)",
        "",
        0,
        {}}},
      {"flag_hidden",
       &R::flag_hidden,
       {"`hidden_s` is above `[testbed] flag_hidden_s` (default 60 s; 0: never flagged)", "", 0, 1, kZeroOne}},
      {"median_decision_ms",
       &R::median_decision_ms,
       {"the median `decision_ms` of the participant's choices (trials.csv); empty with fewer than 5", "ms", 0, {}}},
      {"median_answer_gap_ms",
       &R::median_answer_gap_ms,
       {"the median gap between consecutive stored answers within a mission (server clock, pooled over the "
        "missions); empty with fewer than 5 gaps. It flags nothing: the page's waits keep it long",
        "ms",
        0,
        {}}},
      {"tab_conflicts",
       &R::tab_conflicts,
       {"answers refused because they came from a tab that was no longer the participant's newest (409 `other_tab`, "
        "docs/api.md \"Waits and tabs\")",
        "",
        0,
        {}}},
      {"study_version",
       &R::study_version,
       {"the version of the study's participant-facing texts the participant enrolled with (1, 2, …; a later version "
        "differs in texts only, docs/api.md \"Studies\")",
        "",
        1,
        {}}},
  };
  return table;
}

const std::vector<Column<EventRow>>& columns(const EventRow&) {
  using R = EventRow;
  static const std::vector<Column<R>> table{
      {"study", &R::study, {"the study's name"}},
      {"participant", &R::participant, {"the participant's id"}},
      {"at",
       &R::at,
       {"when the server stored the event (UTC, server clock); for the page's events when their batch arrived",
        "",
        {},
        {},
        {},
        "datetime"}},
      {"client_ms",
       &R::client_ms,
       {"the page's clock for the page's events: time since the page was loaded (`performance.now()`, 0.1 ms), "
        "starting again at every load; empty for the server's events",
        "ms",
        0,
        {}}},
      {"mission",
       &R::mission,
       {"the mission position the event belongs to (1-based); empty outside a mission", "", 1, {}}},
      {"site", &R::site, {"the site (1-based); empty outside a site", "", 1, {}}},
      {"event", &R::event, {"the event's name (below)"}},
      {"detail", &R::detail, {"a JSON object; its keys depend on the event (below)", "", {}, {}, {}, "object"}},
  };
  return table;
}

namespace {

// Where a study's own columns go in a row type's file: missions.csv's at the end, participants.csv's before its
// data-quality flags (data.md: "then one column per pre-experiment item or score, and data-quality flags").
template <class Row>
std::size_t extra_at() {
  const auto& cs = columns(Row{});
  if constexpr (std::is_same_v<Row, ParticipantRow>) {
    for (std::size_t i = 0; i < cs.size(); ++i) {
      if (cs[i].name == "flag_fast") return i;
    }
  }
  return cs.size();
}

// The names of one column under a schema.
template <class Row>
std::vector<std::string> names_of(const Column<Row>& c, const Schema& schema) {
  if (c.per != PerObjective::none) return column_names(c.per, schema);
  return {std::string(c.name)};
}

template <class Row>
std::vector<std::string> all_names(const Schema& schema, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> out;
  const auto& cs = columns(Row{});
  const std::size_t at = extra_at<Row>();
  for (std::size_t i = 0; i <= cs.size(); ++i) {
    if (i == at) out.insert(out.end(), extra.begin(), extra.end());
    if (i == cs.size()) break;
    for (auto& name : names_of(cs[i], schema)) out.push_back(std::move(name));
  }
  return out;
}

template <class Row>
std::string header(const Schema& schema = {}, const std::vector<std::string>& extra = {}) {
  std::string out;
  for (const auto& name : all_names<Row>(schema, extra)) out += (out.empty() ? "" : ",") + name;
  return out + '\n';
}

template <class Row>
void append_row(std::string& out, const Row& row, const Schema& schema = {},
                const std::vector<std::string>& extra = {}) {
  bool first = true;
  const auto& cs = columns(row);
  const std::size_t at = extra_at<Row>();
  const auto next = [&] {
    if (!first) out += ',';
    first = false;
  };
  for (std::size_t i = 0; i <= cs.size(); ++i) {
    if (i == at) {
      for (const auto& cell : extra) {
        next();
        append_field(out, cell);
      }
    }
    if (i == cs.size()) break;
    const auto& c = cs[i];
    std::visit(
        [&](auto member) {
          const auto& v = row.*member;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::vector<double>>) {
            const std::size_t count = column_names(c.per, schema).size();
            for (std::size_t k = 0; k < count; ++k) {
              next();
              if (k < v.size()) append_number(out, v[k]);
            }
            return;
          } else {
            next();
            if constexpr (std::is_same_v<V, std::string>)
              append_field(out, v);
            else if constexpr (std::is_same_v<V, double>)
              append_number(out, v);
            else if constexpr (std::is_same_v<V, std::optional<double>>) {
              if (v) append_number(out, *v);
            } else if constexpr (std::is_same_v<V, std::optional<int>>) {
              if (v) out += std::to_string(*v);
            } else {
              out += std::to_string(v);
            }
          }
        },
        c.member);
  }
  out += '\n';
}

template <class Row>
nlohmann::json row_json(const Row& row, Fields fields, const Schema& schema = {}) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& c : columns(row)) {
    if (fields == Fields::record && !c.record) continue;
    std::visit(
        [&](auto member) {
          const auto& v = row.*member;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::vector<double>>) {
            const auto names = column_names(c.per, schema);
            for (std::size_t k = 0; k < names.size() && k < v.size(); ++k) out[names[k]] = v[k];
          } else if constexpr (std::is_same_v<V, std::optional<double>> || std::is_same_v<V, std::optional<int>>) {
            if (v) out[std::string(c.name)] = *v;
          } else {
            out[std::string(c.name)] = v;
          }
        },
        c.member);
  }
  return out;
}

// A per-objective column read back: the named values, then (the paper's weights name only health's) the last
// weight as 1 − the others. An absent true weight (humans) leaves the vector empty.
template <class Row>
void read_per_objective(const nlohmann::json& json, const Column<Row>& c, std::vector<double>& v,
                        const Schema& schema) {
  v.clear();
  const auto names = column_names(c.per, schema);
  for (const auto& name : names) {
    if (c.per == PerObjective::true_weight) {
      const auto it = json.find(name);
      if (it == json.end() || it->is_null()) {
        v.clear();
        return;
      }
      v.push_back(it->template get<double>());
    } else {
      v.push_back(json.at(name).template get<double>());
    }
  }
  const bool weights = c.per == PerObjective::preference || c.per == PerObjective::estimated_weight ||
                       c.per == PerObjective::true_weight || c.per == PerObjective::weight_estimate;
  if (weights && names.size() + 1 == schema.objectives().size()) {
    double rest = 1.0;
    for (double w : v) rest -= w;
    v.push_back(rest);
  }
}

template <class Row>
void read_json(const nlohmann::json& json, Row& row, Fields fields, const Schema& schema = {}) {
  for (const auto& c : columns(row)) {
    if (fields == Fields::record && !c.record) continue;
    const std::string key(c.name);
    std::visit(
        [&](auto member) {
          auto& v = row.*member;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::vector<double>>) {
            read_per_objective(json, c, v, schema);
          } else if constexpr (std::is_same_v<V, std::optional<double>> || std::is_same_v<V, std::optional<int>>) {
            const auto it = json.find(key);
            if (it == json.end() || it->is_null())
              v.reset();
            else
              v = it->template get<typename V::value_type>();
          } else {
            v = json.at(key).template get<V>();
          }
        },
        c.member);
  }
}

}  // namespace

const std::string& missions_header() {
  static const std::string text = header<MissionRow>();
  return text;
}
const std::string& trials_header() {
  static const std::string text = header<TrialRow>();
  return text;
}
const std::string& questionnaires_header() {
  static const std::string text = header<QuestionnaireRow>();
  return text;
}

const std::string& participants_header() {
  static const std::string text = header<ParticipantRow>();
  return text;
}
const std::string& events_header() {
  static const std::string text = header<EventRow>();
  return text;
}

void append_csv(std::string& out, const MissionRow& row) {
  append_row(out, row);
}
void append_csv(std::string& out, const TrialRow& row) {
  append_row(out, row);
}
void append_csv(std::string& out, const QuestionnaireRow& row) {
  append_row(out, row);
}
void append_csv(std::string& out, const ParticipantRow& row) {
  append_row(out, row);
}
void append_csv(std::string& out, const EventRow& row) {
  append_row(out, row);
}

std::string missions_header(const Schema& schema, const std::vector<std::string>& extra) {
  return header<MissionRow>(schema, extra);
}
std::string trials_header(const Schema& schema) {
  return header<TrialRow>(schema);
}
std::vector<std::string> mission_column_names(const Schema& schema) {
  return all_names<MissionRow>(schema);
}
std::vector<std::string> trial_column_names(const Schema& schema) {
  return all_names<TrialRow>(schema);
}
std::string participants_header(const std::vector<std::string>& extra) {
  return header<ParticipantRow>({}, extra);
}
void append_csv(std::string& out, const MissionRow& row, const Schema& schema, const std::vector<std::string>& extra) {
  append_row(out, row, schema, extra);
}
void append_csv(std::string& out, const TrialRow& row, const Schema& schema) {
  append_row(out, row, schema);
}
void append_csv(std::string& out, const ParticipantRow& row, const std::vector<std::string>& extra) {
  append_row(out, row, {}, extra);
}

nlohmann::json to_json(const MissionRow& row, Fields fields, const Schema& schema) {
  return row_json(row, fields, schema);
}
nlohmann::json to_json(const TrialRow& row, Fields fields, const Schema& schema) {
  return row_json(row, fields, schema);
}
nlohmann::json to_json(const QuestionnaireRow& row, Fields fields) {
  return row_json(row, fields);
}
nlohmann::json to_json(const ParticipantRow& row, Fields fields) {
  return row_json(row, fields);
}
nlohmann::json to_json(const EventRow& row, Fields fields) {
  return row_json(row, fields);
}
void from_json(const nlohmann::json& json, MissionRow& row, Fields fields, const Schema& schema) {
  read_json(json, row, fields, schema);
}
void from_json(const nlohmann::json& json, TrialRow& row, Fields fields, const Schema& schema) {
  read_json(json, row, fields, schema);
}
void from_json(const nlohmann::json& json, QuestionnaireRow& row, Fields fields) {
  read_json(json, row, fields);
}
void from_json(const nlohmann::json& json, ParticipantRow& row, Fields fields) {
  read_json(json, row, fields);
}
void from_json(const nlohmann::json& json, EventRow& row, Fields fields) {
  read_json(json, row, fields);
}

namespace {
// The per-objective world values of data.md: the amount left (budget − spent), or used (Schema::reports_used).
std::vector<double> world_values(const Scenario& scenario, const Schema& schema, const std::vector<double>& spent) {
  std::vector<double> out;
  for (int k = 0; k < scenario.num_objectives(); ++k) {
    const bool used = schema.reports_used(static_cast<std::size_t>(k));
    out.push_back(used ? spent[k] : scenario.objectives()[k].budget - spent[k]);
  }
  return out;
}
}  // namespace

TrialRow trial_row(const MissionRow& id, const Scenario& scenario, const SiteRecord& rec) {
  TrialRow t;
  t.study = id.study, t.participant = id.participant, t.source = id.source, t.mission = id.mission;
  t.strategy = id.strategy;
  t.site = rec.site + 1;
  t.prior_threat = rec.prior_threat, t.after_scan = rec.after_scan;
  t.threat = rec.threat, t.recommendation = rec.recommendation, t.action = rec.action;
  t.agreed = rec.agreed, t.success = rec.success;
  t.trust_report = rec.trust_report, t.trust_estimate = rec.trust_estimate;
  t.weight_estimates = rec.weight_estimate;
  t.alpha0 = rec.fit.theta.alpha0, t.beta0 = rec.fit.theta.beta0, t.v_s = rec.fit.theta.v_s;
  t.v_f = rec.fit.theta.v_f;
  t.amounts = world_values(scenario, Schema(scenario), rec.world_spent);
  t.trust_fit_converged = rec.fit.converged;
  return t;
}

void fill_measures(MissionRow& row, const Scenario& scenario, const std::vector<SiteRecord>& records) {
  const MissionSummary summary = summarize(scenario, records, row.preference);
  row.sites = static_cast<int>(records.size());
  row.average_trust = summary.average_trust;
  row.end_trust = summary.end_trust;
  row.agreements = summary.agreements;
  row.end_amounts = world_values(scenario, Schema(scenario), summary.world_spent);
  row.performance = summary.performance;
  row.estimated_weights = records.back().weight_estimate;
}

}  // namespace tava::study

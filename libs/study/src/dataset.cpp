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

const std::vector<Column<MissionRow>>& columns(const MissionRow&) {
  using R = MissionRow;
  static const std::vector<Column<R>> table{
      {"study", &R::study},
      {"participant", &R::participant},
      {"source", &R::source},
      {"mission", &R::mission},
      {"strategy", &R::strategy},
      {"prior", &R::prior},
      {"layout_seed", &R::layout_seed},
      {"sites", &R::sites, true},
      {"preference_<objective>", &R::preference, false, PerObjective::preference},
      {"initial_trust", &R::initial_trust},
      {"average_trust", &R::average_trust, true},
      {"end_trust", &R::end_trust, true},
      {"agreements", &R::agreements, true},
      {"end_<objective>", &R::end_amounts, true, PerObjective::end},
      {"performance", &R::performance, true},
      {"muir_trust", &R::muir_trust, true},
      {"reliance_intentions", &R::reliance_intentions, true},
      {"workload", &R::workload, true},
      {"estimated_<objective>_weight", &R::estimated_weights, true, PerObjective::estimated_weight},
      {"true_<objective>_weight", &R::true_weights, false, PerObjective::true_weight},
      {"true_alpha0", &R::true_alpha0},
      {"true_beta0", &R::true_beta0},
      {"true_v_s", &R::true_v_s},
      {"true_v_f", &R::true_v_f},
      {"true_kappa", &R::true_kappa},
  };
  return table;
}

const std::vector<Column<TrialRow>>& columns(const TrialRow&) {
  using R = TrialRow;
  static const std::vector<Column<R>> table{
      {"study", &R::study},
      {"participant", &R::participant},
      {"source", &R::source},
      {"mission", &R::mission},
      {"strategy", &R::strategy},
      {"site", &R::site},
      {"prior_threat", &R::prior_threat, true},
      {"after_scan", &R::after_scan},
      {"threat", &R::threat},
      {"recommendation", &R::recommendation},
      {"action", &R::action},
      {"agreed", &R::agreed, true},
      {"success", &R::success, true},
      {"trust_report", &R::trust_report},
      {"trust_estimate", &R::trust_estimate, true},
      {"<objective>_weight_estimate", &R::weight_estimates, true, PerObjective::weight_estimate},
      {"alpha0", &R::alpha0, true},
      {"beta0", &R::beta0, true},
      {"v_s", &R::v_s, true},
      {"v_f", &R::v_f, true},
      {"<objective>", &R::amounts, true, PerObjective::amount},
      {"decision_ms", &R::decision_ms},
      {"trust_fit_converged", &R::trust_fit_converged, true},
      {"reloads", &R::reloads},
      {"wait_interrupted", &R::wait_interrupted},
      {"hidden_ms", &R::hidden_ms},
  };
  return table;
}

const std::vector<Column<QuestionnaireRow>>& columns(const QuestionnaireRow&) {
  using R = QuestionnaireRow;
  static const std::vector<Column<R>> table{
      {"study", &R::study},       {"participant", &R::participant}, {"mission", &R::mission},
      {"strategy", &R::strategy}, {"instrument", &R::instrument},   {"item", &R::item},
      {"response", &R::response}, {"position", &R::position},
  };
  return table;
}

const std::vector<Column<ParticipantRow>>& columns(const ParticipantRow&) {
  using R = ParticipantRow;
  static const std::vector<Column<R>> table{
      {"study", &R::study},
      {"participant", &R::participant},
      {"source", &R::source},
      {"recruitment_platform", &R::recruitment_platform},
      {"pilot", &R::pilot},
      {"excluded", &R::excluded},
      {"started_at", &R::started_at},
      {"completed_at", &R::completed_at},
      {"device", &R::device},
      {"viewport_width", &R::viewport_width},
      {"viewport_height", &R::viewport_height},
      {"flag_fast", &R::flag_fast},
      {"hidden_s", &R::hidden_s},
      {"reloads", &R::reloads},
      {"flag_hidden", &R::flag_hidden},
      {"median_decision_ms", &R::median_decision_ms},
      {"median_answer_gap_ms", &R::median_answer_gap_ms},
      {"tab_conflicts", &R::tab_conflicts},
  };
  return table;
}

const std::vector<Column<EventRow>>& columns(const EventRow&) {
  using R = EventRow;
  static const std::vector<Column<R>> table{
      {"study", &R::study},         {"participant", &R::participant}, {"at", &R::at},
      {"client_ms", &R::client_ms}, {"mission", &R::mission},         {"site", &R::site},
      {"event", &R::event},         {"detail", &R::detail},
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
// The per-objective world values of data.md: the amount left (budget − spent), except the paper's time, whose
// column is the time used.
std::vector<double> world_values(const Scenario& scenario, const Schema& schema, const std::vector<double>& spent) {
  std::vector<double> out;
  for (int k = 0; k < scenario.num_objectives(); ++k) {
    const bool used = schema.paper() && k == 1;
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

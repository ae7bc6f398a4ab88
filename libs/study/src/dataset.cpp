#include "tava/study/dataset.hpp"

#include <charconv>
#include <cmath>
#include <type_traits>

namespace tava::study {

void append_number(std::string& out, double value) {
  char buf[64];
  if (value == 0.0) value = 0.0;  // no "-0"
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, 10);
  out.append(buf, end);
}

void append_field(std::string& out, const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) {
    out += text;
    return;
  }
  out += '"';
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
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
      {"preference_health", &R::preference_health},
      {"initial_trust", &R::initial_trust},
      {"average_trust", &R::average_trust, true},
      {"end_trust", &R::end_trust, true},
      {"agreements", &R::agreements, true},
      {"end_health", &R::end_health, true},
      {"time_used_s", &R::time_used_s, true},
      {"performance", &R::performance, true},
      {"muir_trust", &R::muir_trust, true},
      {"reliance_intentions", &R::reliance_intentions, true},
      {"workload", &R::workload, true},
      {"estimated_health_weight", &R::estimated_health_weight, true},
      {"true_health_weight", &R::true_health_weight},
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
      {"health_weight_estimate", &R::health_weight_estimate, true},
      {"alpha0", &R::alpha0, true},
      {"beta0", &R::beta0, true},
      {"v_s", &R::v_s, true},
      {"v_f", &R::v_f, true},
      {"health", &R::health, true},
      {"time_s", &R::time_s, true},
      {"decision_ms", &R::decision_ms},
      {"trust_fit_converged", &R::trust_fit_converged, true},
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

template <class Row>
std::string header(const std::vector<std::string>& extra = {}) {
  std::string out;
  const auto& cs = columns(Row{});
  const std::size_t at = extra_at<Row>();
  for (std::size_t i = 0; i <= cs.size(); ++i) {
    if (i == at) {
      for (const auto& name : extra) out += (out.empty() ? "" : ",") + name;
    }
    if (i == cs.size()) break;
    if (!out.empty()) out += ',';
    out += cs[i].name;
  }
  return out + '\n';
}

template <class Row>
void append_row(std::string& out, const Row& row, const std::vector<std::string>& extra = {}) {
  bool first = true;
  const auto& cs = columns(row);
  const std::size_t at = extra_at<Row>();
  for (std::size_t i = 0; i <= cs.size(); ++i) {
    if (i == at) {
      for (const auto& cell : extra) {
        if (!first) out += ',';
        first = false;
        append_field(out, cell);
      }
    }
    if (i == cs.size()) break;
    const auto& c = cs[i];
    if (!first) out += ',';
    first = false;
    std::visit(
        [&](auto member) {
          const auto& v = row.*member;
          using V = std::decay_t<decltype(v)>;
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
        },
        c.member);
  }
  out += '\n';
}

template <class Row>
nlohmann::json row_json(const Row& row, Fields fields) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& c : columns(row)) {
    if (fields == Fields::record && !c.record) continue;
    std::visit(
        [&](auto member) {
          const auto& v = row.*member;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::optional<double>> || std::is_same_v<V, std::optional<int>>) {
            if (v) out[std::string(c.name)] = *v;
          } else {
            out[std::string(c.name)] = v;
          }
        },
        c.member);
  }
  return out;
}

template <class Row>
void read_json(const nlohmann::json& json, Row& row, Fields fields) {
  for (const auto& c : columns(row)) {
    if (fields == Fields::record && !c.record) continue;
    const std::string key(c.name);
    std::visit(
        [&](auto member) {
          auto& v = row.*member;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::optional<double>> || std::is_same_v<V, std::optional<int>>) {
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

std::string missions_header(const std::vector<std::string>& extra) {
  return header<MissionRow>(extra);
}
std::string participants_header(const std::vector<std::string>& extra) {
  return header<ParticipantRow>(extra);
}
void append_csv(std::string& out, const MissionRow& row, const std::vector<std::string>& extra) {
  append_row(out, row, extra);
}
void append_csv(std::string& out, const ParticipantRow& row, const std::vector<std::string>& extra) {
  append_row(out, row, extra);
}

nlohmann::json to_json(const MissionRow& row, Fields fields) {
  return row_json(row, fields);
}
nlohmann::json to_json(const TrialRow& row, Fields fields) {
  return row_json(row, fields);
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
void from_json(const nlohmann::json& json, MissionRow& row, Fields fields) {
  read_json(json, row, fields);
}
void from_json(const nlohmann::json& json, TrialRow& row, Fields fields) {
  read_json(json, row, fields);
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

TrialRow trial_row(const MissionRow& id, const Scenario& scenario, const SiteRecord& rec) {
  TrialRow t;
  t.study = id.study, t.participant = id.participant, t.source = id.source, t.mission = id.mission;
  t.strategy = id.strategy;
  t.site = rec.site + 1;
  t.prior_threat = rec.prior_threat, t.after_scan = rec.after_scan;
  t.threat = rec.threat, t.recommendation = rec.recommendation, t.action = rec.action;
  t.agreed = rec.agreed, t.success = rec.success;
  t.trust_report = rec.trust_report, t.trust_estimate = rec.trust_estimate;
  const int health = scenario.objective_index("health"), time = scenario.objective_index("time");
  t.health_weight_estimate = rec.weight_estimate[health < 0 ? 0 : health];
  t.alpha0 = rec.fit.theta.alpha0, t.beta0 = rec.fit.theta.beta0, t.v_s = rec.fit.theta.v_s;
  t.v_f = rec.fit.theta.v_f;
  if (health >= 0) t.health = scenario.objectives()[health].budget - rec.world_spent[health];
  if (time >= 0) t.time_s = rec.world_spent[time];
  t.trust_fit_converged = rec.fit.converged;
  return t;
}

void fill_measures(MissionRow& row, const Scenario& scenario, const std::vector<SiteRecord>& records) {
  const int health = scenario.objective_index("health"), time = scenario.objective_index("time");
  std::vector<double> preference(scenario.num_objectives(), 0.0);
  if (health >= 0 && time >= 0 && scenario.num_objectives() == 2) {
    preference[health] = row.preference_health;
    preference[time] = 1.0 - row.preference_health;
  } else {
    preference.assign(scenario.num_objectives(), 1.0 / scenario.num_objectives());
  }
  const MissionSummary summary = summarize(scenario, records, preference);
  row.sites = static_cast<int>(records.size());
  row.average_trust = summary.average_trust;
  row.end_trust = summary.end_trust;
  row.agreements = summary.agreements;
  if (health >= 0) row.end_health = scenario.objectives()[health].budget - summary.world_spent[health];
  if (time >= 0) row.time_used_s = summary.world_spent[time];
  row.performance = summary.performance;
  row.estimated_health_weight = records.back().weight_estimate[health < 0 ? 0 : health];
}

}  // namespace tava::study

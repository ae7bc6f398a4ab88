// The report's analysis: the studies and measures of missions.csv, an rm-ANOVA (or descriptives with the
// reason) per measure, the trust curves of trials.csv, the Objectives section (analysis.hpp).
#include "analysis.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "participants.hpp"
#include "tava/core/error.hpp"
#include "tava/core/strategy.hpp"
#include "tava/stats/descriptives.hpp"
#include "tava/stats/error.hpp"
#include "tava/stats/format.hpp"
#include "tava/stats/svg.hpp"
#include "tava/stats/table.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/measures.hpp"
#include "tava/study/task.hpp"

namespace tava::report::detail {

// Table 1's columns: the paper's strategies first, in its order; others (e.g. aligned) after them.
const std::vector<std::string>& strategy_order() {
  static const std::vector<std::string> order = {std::string(to_string(Strategy::non_learner)),
                                                 std::string(to_string(Strategy::non_adaptive_learner)),
                                                 std::string(to_string(Strategy::adaptive_learner))};
  return order;
}

// `seen` in Table 1's order: the paper's strategies first, others as they appear.
std::vector<std::string> ordered_strategies(const std::vector<std::string>& seen) {
  std::vector<std::string> sorted;
  for (const auto& s : strategy_order()) {
    if (std::find(seen.begin(), seen.end(), s) != seen.end()) sorted.push_back(s);
  }
  for (const auto& s : seen) {
    if (std::find(sorted.begin(), sorted.end(), s) == sorted.end()) sorted.push_back(s);
  }
  return sorted;
}

stats::Value finite_or_null(double v) {
  return std::isfinite(v) ? stats::Value(v) : std::nullopt;
}

std::vector<std::string> strategies_of(const StudyReport& s) {
  for (const auto& m : s.measures) {
    std::vector<std::string> names;
    for (const auto& c : m.result.conditions) names.push_back(c.name);
    return names;
  }
  return {};
}

// The strategies of the Objectives table: Table 1's, else those of its first measure.
std::vector<std::string> objective_strategies(const StudyReport& s) {
  auto names = strategies_of(s);
  if (names.empty() && !s.objectives.empty()) {
    for (const auto& c : s.objectives.front().result.conditions) names.push_back(c.name);
  }
  return names;
}

// Per study: trust_report by strategy × site (mean and SE over rows, one row per participant).
void add_trust_curves(const stats::CsvTable& trials, const std::string& study, bool has_study, StudyReport& report) {
  const auto cs = trials.find_column("study");
  const std::size_t strategy = trials.column("strategy"), site = trials.column("site"),
                    trust = trials.column("trust_report");
  const std::size_t participant = trials.column("participant");
  std::map<std::string, std::map<double, std::vector<double>>> values;
  std::map<std::string, std::set<std::string>> people;
  std::vector<std::string> order;
  for (std::size_t r = 0; r < trials.num_rows(); ++r) {
    if (has_study && cs && trials.at(r, *cs) != study) continue;
    if (trials.is_missing(r, trust)) continue;
    const auto& name = trials.at(r, strategy);
    if (!values.count(name)) order.push_back(name);
    values[name][trials.number(r, site)].push_back(trials.number(r, trust));
    people[name].insert(trials.at(r, participant));
  }
  for (const auto& name : ordered_strategies(order)) {
    TrustCurve curve;
    curve.strategy = name;
    curve.participants = people[name].size();
    for (const auto& [x, ys] : values[name]) {
      const auto sum = stats::summarize(ys);
      curve.site.push_back(x);
      curve.mean.push_back(sum.mean);
      curve.se.push_back(sum.se);
    }
    report.trust.push_back(curve);
  }
}

// missions.csv's last column of data.md; per-mission questionnaire scores `<questionnaire>_<score>` follow it.
constexpr std::string_view kLastKnownColumn = "true_kappa";

std::string questionnaire_label(const std::string& column) {
  static const std::map<std::string, std::string, std::less<>> tlx = {
      {"tlx_mental", "NASA-TLX: mental demand"},
      {"tlx_physical", "NASA-TLX: physical demand"},
      {"tlx_temporal", "NASA-TLX: temporal demand"},
      {"tlx_performance", "NASA-TLX: performance (reverse-coded: high = poor)"},
      {"tlx_effort", "NASA-TLX: effort"},
      {"tlx_frustration", "NASA-TLX: frustration"}};
  const auto it = tlx.find(column);
  return it != tlx.end() ? it->second : column;
}

// The columns after kLastKnownColumn that are not Table 1 measures, in file order.
std::vector<MeasureColumn> questionnaire_measures(const stats::CsvTable& missions) {
  std::vector<MeasureColumn> out;
  const auto last = missions.find_column(kLastKnownColumn);
  if (!last) return out;
  const auto known = study::table1_measures();
  for (std::size_t c = *last + 1; c < missions.num_columns(); ++c) {
    const std::string& name = missions.header()[c];
    if (std::any_of(known.begin(), known.end(), [&](const auto& m) { return m.column == name; })) continue;
    out.push_back({name, questionnaire_label(name)});
  }
  return out;
}

// The studies of missions.csv in order of first appearance (one unnamed "study" without a study column).
std::vector<std::string> study_names(const stats::CsvTable& missions) {
  std::vector<std::string> names;
  if (const auto col = missions.find_column("study")) {
    for (std::size_t r = 0; r < missions.num_rows(); ++r) {
      if (std::find(names.begin(), names.end(), missions.at(r, *col)) == names.end())
        names.push_back(missions.at(r, *col));
    }
  }
  if (names.empty()) names.push_back("study");
  return names;
}

std::string questionnaire_note(const stats::CsvTable& q, const std::vector<MeasureColumn>& extra) {
  const std::size_t inst = q.column("instrument");
  std::map<std::string, std::size_t> counts;
  for (std::size_t r = 0; r < q.num_rows(); ++r) ++counts[q.at(r, inst)];
  std::string s = "questionnaires.csv: ";
  bool first = true;
  for (const auto& [name, count] : counts) {
    s += (first ? "" : ", ") + name + " " + std::to_string(count) + " responses";
    first = false;
  }
  s += " (the per-mission scores used are missions.csv's muir_trust, reliance_intentions and workload columns";
  for (std::size_t i = 0; i < extra.size(); ++i)
    s += (i == 0 ? ", and its questionnaire scores " : ", ") + extra[i].column;
  return s + ").";
}

// Per strategy (in the report's order): n, mean, and SD and SE where n > 1 (NaN: undefined).
std::vector<stats::ConditionSummary> condition_summaries(std::map<std::string, std::vector<double>>& values,
                                                         const std::vector<std::string>& seen) {
  std::vector<stats::ConditionSummary> out;
  for (const auto& name : ordered_strategies(seen)) {
    const stats::Summary d = stats::summarize(values[name]);
    const double undefined = std::numeric_limits<double>::quiet_NaN();
    out.push_back({name, d.n, d.mean, d.n > 1 ? d.sd : undefined, d.n > 1 ? d.se : undefined});
  }
  return out;
}

// A measure of data that do not allow a repeated-measures ANOVA yet — fewer than 2 participants with a value
// for every strategy, or fewer than 2 strategies (e.g. a pilot of one): per-strategy descriptives over the
// values there are (SD undefined for one value) and the reason. std::nullopt when the ANOVA can run.
std::optional<MeasureResult> descriptives_only(const stats::CsvTable& sub, const MeasureColumn& measure,
                                               std::size_t col) {
  const std::size_t cp = sub.column("participant"), cs = sub.column("strategy");
  std::map<std::string, std::vector<double>> values;
  std::map<std::string, std::set<std::string>> strategies_of_participant;
  std::vector<std::string> seen;
  for (std::size_t r = 0; r < sub.num_rows(); ++r) {
    if (sub.is_missing(r, col)) continue;
    const std::string& strategy = sub.at(r, cs);
    if (!values.count(strategy)) seen.push_back(strategy);
    values[strategy].push_back(sub.number(r, col));
    strategies_of_participant[sub.at(r, cp)].insert(strategy);
  }
  std::size_t complete = 0;
  for (const auto& [participant, strategies] : strategies_of_participant)
    complete += strategies.size() == values.size();
  if (complete >= 2 && values.size() >= 2) return std::nullopt;
  MeasureResult m;
  m.measure = measure;
  m.result.n_participants = strategies_of_participant.size();
  m.result.k_levels = values.size();
  m.result.conditions = condition_summaries(values, seen);
  m.untested =
      values.size() < 2
          ? "a repeated-measures ANOVA needs at least 2 strategies; the data have " + std::to_string(values.size())
          : "a repeated-measures ANOVA needs at least 2 participants with a value for every strategy; the data "
            "have " +
                std::to_string(complete);
  return m;
}

nlohmann::json descriptives_json(const stats::RmAnovaResult& r) {
  nlohmann::json doc = {{"n_participants", r.n_participants}, {"k_levels", r.k_levels}};
  auto& conditions = doc["conditions"] = nlohmann::json::array();
  for (const auto& c : r.conditions) {
    conditions.push_back({{"name", c.name},
                          {"n", c.n},
                          {"mean", c.mean},
                          {"sd", value_json(finite_or_null(c.sd))},
                          {"se", value_json(finite_or_null(c.se))}});
  }
  return doc;
}

// One measure's column of `sub` analysed like Table 1's: the ANOVA, or descriptives with the reason; std::nullopt
// with a note when the column is absent or empty. Its results.json object is appended to `results`. An
// `objective` with F undefined (0/0, e.g. a constant column) is reported as descriptives with that reason.
std::optional<MeasureResult> analyse(const stats::CsvTable& sub, const MeasureColumn& measure, const std::string& name,
                                     bool objective, std::vector<std::string>& notes, nlohmann::json& results) {
  const std::string &column = measure.column, &label = measure.label;
  const auto col = sub.find_column(column);
  if (!col) {
    notes.push_back(label + ": skipped, no column '" + column + "'.");
    return std::nullopt;
  }
  bool any = false;
  for (std::size_t r = 0; r < sub.num_rows() && !any; ++r) any = !sub.is_missing(r, *col);
  if (!any) {
    notes.push_back(label + ": skipped, column '" + column + "' is empty for every participant (e.g. simulated data).");
    return std::nullopt;
  }
  std::optional<MeasureResult> descriptive = descriptives_only(sub, measure, *col);
  if (descriptive) {
    notes.push_back(label + ": " + descriptive->untested + ".");
    auto j = descriptives_json(descriptive->result);
    j["study"] = name;
    j["measure"] = column;
    j["reported"] = nullptr;
    j["note"] = descriptive->untested;
    results.push_back(j);
    return descriptive;
  }
  auto data = stats::to_wide(sub, {"participant", "strategy", column, strategy_order(), true});
  MeasureResult m;
  m.measure = measure;
  m.result = stats::rm_anova(data.data);
  m.dropped = data.dropped;
  m.test = stats::reported_test(m.result);
  m.intervals = stats::effect_intervals(m.result, m.test);
  if (!m.dropped.empty()) {
    notes.push_back(label + ": " + std::to_string(m.dropped.size()) +
                    " participant(s) without a value for every strategy excluded (listwise).");
  }
  auto j = anova_json(m.result, m.intervals);
  j["study"] = name;
  j["measure"] = column;
  j["reported"] = reported_json(m.test, m.intervals);
  j["reported"]["text"] = results_sentence(m);
  j["dropped_participants"] = m.dropped;
  if (objective && !m.result.anova.F) {
    m.untested = "no variance within participants (F undefined)";
    m.undefined_f = true;
    m.test = {};
    m.result.pairwise.clear();
    j["reported"] = nullptr;
    j["note"] = m.untested;
  }
  results.push_back(j);
  return m;
}

// "Battery" → "battery" in a phrase ("End battery"); an acronym ("CO2") stays.
std::string in_phrase(const std::string& label) {
  std::string s = label;
  if (s.size() >= 2 && std::isupper(static_cast<unsigned char>(s[0])) &&
      !std::isupper(static_cast<unsigned char>(s[1])))
    s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

std::string with_unit(const std::string& text, const std::string& unit) {
  return unit.empty() ? text : text + " (" + unit + ")";
}

// The objectives missions.csv's columns name (data.md, "Scenarios beyond the paper"): the ids of its
// preference_<id> columns, else of its end_<id> columns (end_trust is a Table 1 measure); the paper's files
// (preference_health only, or end_health / time_used_s) are the paper's task. Labelled by the paper's task or,
// for other ids, by the id ("state_of_charge" → "State of charge"), without a unit.
std::vector<Objective> objectives_in(const stats::CsvTable& missions) {
  std::vector<std::string> ids;
  for (const auto& c : missions.header()) {
    if (c.rfind("preference_", 0) == 0) ids.push_back(c.substr(11));
  }
  if (ids.empty()) {
    for (const auto& c : missions.header()) {
      if (c.rfind("end_", 0) == 0 && c != "end_trust") ids.push_back(c.substr(4));
    }
  }
  if (ids == std::vector<std::string>{"health"} || (ids.empty() && missions.find_column("time_used_s")))
    return objectives_of(study::paper_task({}, 1.0, 15.0));
  std::vector<Objective> out;
  for (const auto& id : ids) {
    std::string label = id;
    std::replace(label.begin(), label.end(), '_', ' ');
    label[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(label[0])));
    out.push_back({id, label, ""});
  }
  return out;
}

// Per-strategy descriptives (Table 1's order) of value(row) over the rows where it is defined: an Objectives row
// that is not tested.
MeasureResult strategy_descriptives(const stats::CsvTable& sub, const MeasureColumn& measure,
                                    const std::function<std::optional<double>(std::size_t row)>& value) {
  const std::size_t cp = sub.column("participant"), cs = sub.column("strategy");
  std::map<std::string, std::vector<double>> values;
  std::set<std::string> people;
  std::vector<std::string> seen;
  for (std::size_t r = 0; r < sub.num_rows(); ++r) {
    const auto v = value(r);
    if (!v) continue;
    if (!values.count(sub.at(r, cs))) seen.push_back(sub.at(r, cs));
    values[sub.at(r, cs)].push_back(*v);
    people.insert(sub.at(r, cp));
  }
  MeasureResult m;
  m.measure = measure;
  m.descriptive = true;
  m.untested = "per-strategy descriptives (not tested)";
  m.result.n_participants = people.size();
  m.result.k_levels = values.size();
  m.result.conditions = condition_summaries(values, seen);
  return m;
}

// A column of `sub` with a value in some row; else std::nullopt and a note naming it.
std::optional<std::size_t> filled_column(const stats::CsvTable& sub, const std::string& column,
                                         const std::string& label, std::vector<std::string>& notes) {
  const auto col = sub.find_column(column);
  if (!col) {
    notes.push_back(label + ": skipped, no column '" + column + "'.");
    return std::nullopt;
  }
  for (std::size_t r = 0; r < sub.num_rows(); ++r) {
    if (!sub.is_missing(r, *col)) return col;
  }
  notes.push_back(label + ": skipped, column '" + column + "' is empty for every participant.");
  return std::nullopt;
}

// The Objectives section of one study: per objective its outcome (end_<id>; the paper's end_health, time_used_s)
// analysed like Table 1's measures, then per objective its estimated weight and, with true weights, the estimate's
// absolute error, as per-strategy descriptives. Every object is appended to `results` (objectives.json).
void add_objectives(const stats::CsvTable& sub, const std::vector<Objective>& objectives, StudyReport& report,
                    nlohmann::json& results) {
  std::vector<std::string> ids;
  for (const auto& o : objectives) ids.push_back(o.id);
  const study::Schema schema(ids);
  report.objectives_section = true;
  const auto ends = study::column_names(study::PerObjective::end, schema);
  for (std::size_t k = 0; k < ends.size() && k < objectives.size(); ++k) {
    const Objective& o = objectives[k];
    const bool used = schema.reports_used(k);
    const MeasureColumn measure{ends[k], with_unit(used ? o.label + " used" : "End " + in_phrase(o.label), o.unit)};
    auto m = analyse(sub, measure, report.name, true, report.objective_notes, results);
    if (!m) continue;
    results.back()["objective"] = o.id;
    results.back()["kind"] = "outcome";
    report.objectives.push_back(std::move(*m));
  }
  const auto estimated = study::column_names(study::PerObjective::estimated_weight, schema);
  const auto truth = study::column_names(study::PerObjective::true_weight, schema);
  const auto add = [&](MeasureResult m, const Objective& o, const char* kind) {
    auto j = descriptives_json(m.result);
    j["study"] = report.name;
    j["measure"] = m.column();
    j["objective"] = o.id;
    j["kind"] = kind;
    j["reported"] = nullptr;
    j["note"] = m.untested;
    results.push_back(j);
    report.objectives.push_back(std::move(m));
  };
  for (std::size_t k = 0; k < estimated.size() && k < objectives.size(); ++k) {
    const Objective& o = objectives[k];
    const std::string label = "Estimated " + in_phrase(o.label) + " weight";
    const auto est = filled_column(sub, estimated[k], label, report.objective_notes);
    if (!est) continue;
    add(strategy_descriptives(sub, {estimated[k], label}, [&](std::size_t r) { return sub.optional_number(r, *est); }),
        o, "estimated_weight");
    const std::string error_label = label + ", absolute error";
    const auto tru = filled_column(sub, truth[k], error_label, report.objective_notes);
    if (!tru) continue;
    add(strategy_descriptives(sub, {estimated[k] + "_abs_error", error_label},
                              [&](std::size_t r) -> std::optional<double> {
                                const auto e = sub.optional_number(r, *est), t = sub.optional_number(r, *tru);
                                if (!e || !t) return std::nullopt;
                                return std::abs(*e - *t);
                              }),
        o, "weight_error");
  }
}

// One study's section: an ANOVA per measure with data, its bar chart, the trust curves.
StudyReport study_report(const Tables& tables, const std::vector<MeasureColumn>& measures,
                         const std::vector<Objective>& objectives, const std::string& name, nlohmann::json& results,
                         nlohmann::json& objective_results) {
  const auto& missions = tables.missions;
  const auto study_col = missions.find_column("study");
  StudyReport report;
  report.name = name;
  report.slug = slug(name);
  const auto sub =
      study_col ? missions.filter([&](std::size_t r) { return missions.at(r, *study_col) == name; }) : missions;
  std::set<std::string> people;
  for (std::size_t r = 0; r < sub.num_rows(); ++r) people.insert(sub.at(r, sub.column("participant")));
  report.participants = people.size();
  if (tables.participants)
    report.participants_table = detail::participants_table(*tables.participants, name, study_col.has_value(), people);
  if (auto src = sub.find_column("source")) {
    std::set<std::string> sources;
    for (std::size_t r = 0; r < sub.num_rows(); ++r) sources.insert(sub.at(r, *src));
    report.sources.assign(sources.begin(), sources.end());
  }
  for (const auto& measure : measures) {
    if (auto m = analyse(sub, measure, name, false, report.notes, results)) report.measures.push_back(std::move(*m));
  }
  if (!objectives.empty()) add_objectives(sub, objectives, report, objective_results);
  for (const auto& m : report.measures)
    report.figures.push_back({report.slug + "_" + m.column() + ".svg", figure_bar(m)});
  for (const auto& m : report.objectives) {
    if (!m.descriptive && !m.undefined_f)
      report.objective_figures.push_back({report.slug + "_" + m.column() + ".svg", figure_bar(m)});
  }
  if (tables.trials) {
    if (!tables.trials->find_column("trust_report")) {
      report.notes.push_back("trials.csv has no trust_report column: no trust-over-sites chart.");
    } else {
      add_trust_curves(*tables.trials, name, study_col.has_value(), report);
      if (!report.trust.empty()) {
        report.figures.push_back({report.slug + "_trust_over_sites.svg", figure_trust(report)});
      } else {
        report.notes.push_back("trials.csv has no trust reports for this study: no trust-over-sites chart.");
      }
    }
  }
  return report;
}

}  // namespace tava::report::detail

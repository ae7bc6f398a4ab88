#include "tava/report/report.hpp"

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

#include "analysis.hpp"
#include "participants.hpp"
#include "tava/core/error.hpp"
#include "tava/core/strategy.hpp"
#include "tava/report/preregistration.hpp"
#include "tava/stats/descriptives.hpp"
#include "tava/stats/error.hpp"
#include "tava/stats/format.hpp"
#include "tava/stats/svg.hpp"
#include "tava/stats/table.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/measures.hpp"
#include "tava/study/task.hpp"

namespace tava::report {

std::string detail::plain(const stats::Value& v) {
  if (!v) return "";
  if (std::isinf(*v)) return *v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", *v);
  return buf;
}

using namespace detail;

std::vector<Objective> objectives_of(const study::Task& task) {
  std::vector<Objective> out;
  for (const auto& o : task.objectives) out.push_back({o.id, o.label, o.unit});
  return out;
}

Tables tables_from_csv(std::string_view missions_csv, std::optional<std::string_view> trials_csv,
                       std::optional<std::string_view> questionnaires_csv,
                       std::optional<std::string_view> participants_csv) {
  Tables t;
  t.missions = stats::parse_csv(missions_csv, "missions.csv");
  if (trials_csv) t.trials = stats::parse_csv(*trials_csv, "trials.csv");
  if (questionnaires_csv) t.questionnaires = stats::parse_csv(*questionnaires_csv, "questionnaires.csv");
  if (participants_csv) t.participants = stats::parse_csv(*participants_csv, "participants.csv");
  return t;
}

const std::string& Report::file(std::string_view path) const {
  for (const auto& f : files) {
    if (f.path == path) return f.content;
  }
  throw std::out_of_range("report: no file '" + std::string(path) + "'");
}

Report build_report(const Tables& tables) {
  Report out;
  out.results = nlohmann::json::array();
  std::vector<StudyReport> studies;
  {
    (void)tables.missions.column("participant");
    (void)tables.missions.column("strategy");
    const auto names = study_names(tables.missions);
    if (names.size() > 1)
      out.notes.push_back(std::to_string(names.size()) + " studies in missions.csv, reported separately.");
    if (!tables.trials) out.notes.push_back("No trials.csv: no trust-over-sites chart.");
    const auto extra = questionnaire_measures(tables.missions);
    if (tables.questionnaires) out.notes.push_back(questionnaire_note(*tables.questionnaires, extra));
    if (tables.missions.num_rows() == 0) throw InvalidInput("missions.csv: no finished missions yet");
    std::vector<MeasureColumn> measures;
    for (const auto& m : study::table1_measures()) measures.push_back({std::string(m.column), std::string(m.label)});
    measures.insert(measures.end(), extra.begin(), extra.end());
    out.objectives = nlohmann::json::array();
    const auto objectives = tables.objectives.empty() ? objectives_in(tables.missions) : tables.objectives;
    for (const auto& name : names)
      studies.push_back(study_report(tables, measures, objectives, name, out.results, out.objectives));
  }

  // Table 1 in three formats; several studies: one table each (CSV: one file with a study column).
  std::string md, tex;
  for (const auto& s : studies) {
    const auto t = table1(s);
    md += stats::to_markdown(t) + "\n";
    tex += stats::to_latex(t) + "\n";
  }
  out.files = {{"table1.md", md}, {"table1.tex", tex}, {"table1.csv", measures_csv(studies, false)}};
  if (tables.participants) {
    std::string pmd, ptex;
    std::vector<detail::ParticipantsTable> all;
    for (const auto& s : studies) {
      const auto t = detail::participants_text_table(*s.participants_table);
      pmd += stats::to_markdown(t) + "\n";
      ptex += stats::to_latex(t) + "\n";
      all.push_back(*s.participants_table);
    }
    out.files.insert(
        out.files.end(),
        {{"participants.md", pmd}, {"participants.tex", ptex}, {"participants.csv", detail::participants_csv(all)}});
  }
  out.files.insert(out.files.end(), {{"report.md", markdown_report(studies, out.notes)},
                                     {"results.json", out.results.dump(2) + "\n"},
                                     {"report.html", html_page(studies, tables.source, out.notes)}});
  if (std::any_of(studies.begin(), studies.end(), [](const auto& s) { return s.objectives_section; })) {
    std::string omd, otex;
    for (const auto& s : studies) {
      if (!s.objectives_section) continue;
      const auto t = objectives_table(s);
      omd += stats::to_markdown(t) + "\n";
      otex += stats::to_latex(t) + "\n";
    }
    out.files.insert(out.files.end(), {{"objectives.md", omd},
                                       {"objectives.tex", otex},
                                       {"objectives.csv", measures_csv(studies, true)},
                                       {"objectives.json", out.objectives.dump(2) + "\n"}});
  }
  for (const auto& s : studies) {
    for (const auto& f : s.figures) out.files.push_back({"figures/" + f.path, f.content});
    for (const auto& f : s.objective_figures) out.files.push_back({"figures/" + f.path, f.content});
    StudySummary summary{s.name, s.participants, {}, s.notes, {}, {}, s.objective_notes};
    if (s.participants_table) summary.participants_text = detail::participants_sentence(*s.participants_table);
    for (const auto& m : s.measures) summary.measures.push_back({m.label(), results_sentence(m)});
    for (const auto& m : s.objectives) summary.objectives.push_back({m.label(), objective_sentence(m)});
    out.studies.push_back(std::move(summary));
  }
  if (tables.plan)
    add_plan_check(out,
                   check_plan(*tables.plan, out, plan_data(*tables.plan, tables.study_sha256, tables.participants)));
  return out;
}

std::string report_html(const Tables& tables) {
  return build_report(tables).html();
}

nlohmann::json value_json(const stats::Value& v) {
  if (!v) return nullptr;
  if (std::isinf(*v)) return *v > 0 ? "inf" : "-inf";
  return *v;
}

namespace {
nlohmann::json interval_json(const std::optional<stats::Interval>& i, double level) {
  if (!i) return nullptr;
  return {{"level", level}, {"lower", i->lower}, {"upper", i->upper}};
}
}  // namespace

nlohmann::json reported_json(const stats::ReportedTest& test, const stats::EffectIntervals& intervals) {
  return {{"correction", test.greenhouse_geisser ? "greenhouse-geisser" : "none"},
          {"df1", test.df1},
          {"df2", test.df2},
          {"p", value_json(test.p)},
          {"partial_eta_squared_ci", interval_json(intervals.partial_eta_squared, stats::kEtaSquaredConfidence)}};
}

nlohmann::json anova_json(const stats::RmAnovaResult& r, const stats::EffectIntervals& intervals) {
  const auto& a = r.anova;
  nlohmann::json doc = {{"n_participants", r.n_participants},
                        {"k_levels", r.k_levels},
                        {"anova",
                         {{"F", value_json(a.F)},
                          {"df1", a.df1},
                          {"df2", a.df2},
                          {"p", value_json(a.p)},
                          {"ss_effect", a.ss_effect},
                          {"ss_error", a.ss_error},
                          {"ss_subjects", a.ss_subjects},
                          {"ms_effect", a.ms_effect},
                          {"ms_error", a.ms_error},
                          {"partial_eta_squared", value_json(a.partial_eta_squared)},
                          {"generalized_eta_squared", value_json(a.generalized_eta_squared)}}},
                        {"mauchly",
                         {{"w", value_json(r.mauchly.w)},
                          {"chi_square", value_json(r.mauchly.chi_square)},
                          {"df", value_json(r.mauchly.df)},
                          {"p", value_json(r.mauchly.p)}}},
                        {"greenhouse_geisser",
                         {{"epsilon", value_json(r.greenhouse_geisser.epsilon)},
                          {"df1", value_json(r.greenhouse_geisser.df1)},
                          {"df2", value_json(r.greenhouse_geisser.df2)},
                          {"p", value_json(r.greenhouse_geisser.p)}}},
                        {"huynh_feldt",
                         {{"epsilon", value_json(r.huynh_feldt.epsilon)},
                          {"epsilon_raw", value_json(r.huynh_feldt.epsilon_raw)},
                          {"df1", value_json(r.huynh_feldt.df1)},
                          {"df2", value_json(r.huynh_feldt.df2)},
                          {"p", value_json(r.huynh_feldt.p)}}}};
  auto& conditions = doc["conditions"] = nlohmann::json::array();
  for (const auto& c : r.conditions) {
    conditions.push_back({{"name", c.name}, {"n", c.n}, {"mean", c.mean}, {"sd", c.sd}, {"se", c.se}});
  }
  auto& pairwise = doc["pairwise"] = nlohmann::json::array();
  for (std::size_t i = 0; i < r.pairwise.size(); ++i) {
    const auto& c = r.pairwise[i];
    const auto& ci = intervals.pairwise.at(i);
    pairwise.push_back({{"a", c.a},
                        {"b", c.b},
                        {"mean_difference", c.mean_difference},
                        {"sd_difference", c.sd_difference},
                        {"t", value_json(c.t)},
                        {"df", c.df},
                        {"p", value_json(c.p)},
                        {"p_bonferroni", value_json(c.p_bonferroni)},
                        {"cohens_dz", value_json(c.cohens_dz)},
                        {"mean_difference_ci", interval_json(ci.mean_difference, stats::kPairwiseConfidence)},
                        {"cohens_dz_ci", interval_json(ci.cohens_dz, stats::kPairwiseConfidence)}});
  }
  return doc;
}

}  // namespace tava::report

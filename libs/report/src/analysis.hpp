// The report's analysis (analysis.cpp: which measures and studies, the ANOVAs, descriptives, trust curves, the
// Objectives section) and its rendering (render.cpp: sentences, tables, charts, Markdown, HTML, CSV), shared by
// build_report (report.cpp).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "participants.hpp"
#include "tava/report/report.hpp"
#include "tava/stats/csv.hpp"
#include "tava/stats/rm_anova.hpp"
#include "tava/stats/table.hpp"

namespace tava::report::detail {

// A column of missions.csv the report analyses: a Table 1 measure or a per-mission questionnaire score.
struct MeasureColumn {
  std::string column, label;
};

struct MeasureResult {
  MeasureColumn measure;
  stats::RmAnovaResult result;  // untested: only n_participants, k_levels and the conditions' descriptives
  std::vector<std::string> dropped;
  stats::ReportedTest test;          // GG corrected when Mauchly's test rejected sphericity
  std::string untested;              // why there is no ANOVA (fewer than 2 participants or strategies); empty: tested
  bool undefined_f = false;          // untested because F is 0/0 (no variance within participants): no chart
  bool descriptive = false;          // an Objectives row that is never tested (an estimated weight, its error)
  stats::EffectIntervals intervals;  // tested: ηp²'s (on `test`) and the pairs' intervals
  [[nodiscard]] const std::string& label() const { return measure.label; }
  [[nodiscard]] const std::string& column() const { return measure.column; }
};

struct TrustCurve {
  std::string strategy;
  std::vector<double> site, mean, se;
  std::size_t participants = 0;
};

struct StudyReport {
  std::string name, slug;
  std::size_t participants = 0;
  std::vector<std::string> sources;
  std::vector<MeasureResult> measures;
  std::vector<std::string> notes;
  std::vector<TrustCurve> trust;
  std::vector<File> figures;                                    // paths relative to figures/
  std::optional<detail::ParticipantsTable> participants_table;  // when there is a participants.csv
  // The Objectives section: each objective's outcome (tested), estimated weight and its error (descriptives).
  std::vector<MeasureResult> objectives;
  std::vector<std::string> objective_notes;
  std::vector<File> objective_figures;  // paths relative to figures/
  bool objectives_section = false;      // missions.csv names objectives (even when their columns are absent)
};

// analysis.cpp
const std::vector<std::string>& strategy_order();
std::vector<std::string> ordered_strategies(const std::vector<std::string>& seen);
stats::Value finite_or_null(double v);
std::vector<std::string> strategies_of(const StudyReport& s);
std::vector<std::string> objective_strategies(const StudyReport& s);
std::vector<MeasureColumn> questionnaire_measures(const stats::CsvTable& missions);
std::vector<std::string> study_names(const stats::CsvTable& missions);
std::string questionnaire_note(const stats::CsvTable& q, const std::vector<MeasureColumn>& extra);
std::vector<Objective> objectives_in(const stats::CsvTable& missions);
StudyReport study_report(const Tables& tables, const std::vector<MeasureColumn>& measures,
                         const std::vector<Objective>& objectives, const std::string& name, nlohmann::json& results,
                         nlohmann::json& objective_results);

// render.cpp
std::string slug(const std::string& s);
std::string results_sentence(const MeasureResult& m);
std::string objective_sentence(const MeasureResult& m);
stats::TextTable table1(const StudyReport& s);
stats::TextTable objectives_table(const StudyReport& s);
std::string figure_bar(const MeasureResult& m);
std::string figure_trust(const StudyReport& s);
std::string html_page(const std::vector<StudyReport>& studies, const std::string& source,
                      const std::vector<std::string>& global_notes);
std::string markdown_report(const std::vector<StudyReport>& studies, const std::vector<std::string>& global_notes);
std::string measures_csv(const std::vector<StudyReport>& studies, bool objectives);

}  // namespace tava::report::detail

// The paper's analysis of study data (data.md), in memory: Table 1 (mean ± SD per measure × strategy with
// significance marks) in Markdown, LaTeX and CSV, the results as the paper writes them, SVG charts (a bar chart
// per measure, trust over sites), the Objectives section (each objective's outcome tested like Table 1's measures,
// its estimated weight per strategy) and one offline HTML page embedding everything. No files, no std::cout: the
// caller reads the tables and writes the files (`tava report`) or serves the page (`/api/admin/report`).
// The statistics are libs/stats'; the measures are study::table1_measures().
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tava/stats/csv.hpp"
#include "tava/stats/rm_anova.hpp"

namespace tava::study {
struct Task;
}

namespace tava::report {

// An objective of the study's task (study::ObjectiveSpec's id, label, unit): names its rows in the Objectives
// section ("End battery (%)").
struct Objective {
  std::string id, label, unit;
};
// The objectives of a task (`study.task()`), for Tables::objectives.
std::vector<Objective> objectives_of(const study::Task& task);

// The study data: missions.csv (required; a `study` column splits it into one section per study; per-mission
// questionnaire scores after its true_kappa column are analysed like Table 1's measures), trials.csv (trust
// over sites), questionnaires.csv (summarised only) and participants.csv (the participants table of the
// participants with a mission), each absent when std::nullopt. The Objectives section analyses missions.csv's
// per-objective columns (data.md, "Scenarios beyond the paper") of `objectives`; empty: the objectives its
// preference_<id> (else end_<id>) columns name, labelled by their ids (the paper's health and time by the paper's
// task).
struct Tables {
  std::string source;  // where the data came from, shown in report.html (`tava report`: the --data folder)
  stats::CsvTable missions;
  std::optional<stats::CsvTable> trials, questionnaires, participants;
  std::vector<Objective> objectives;  // `tava report`: from the data folder's study.toml when there is one
  // A plan to check the data against (preregistration.hpp): `tava report --plan`'s plan.json, or a served
  // study's own [preregistration] (study_plan). The report then has the Preregistration section (report.md,
  // report.html, preregistration.md, preregistration.json). study_sha256: of the data's study definition
  // (stored form); none: unknown (a deviation).
  std::optional<nlohmann::json> plan;
  std::optional<std::string> study_sha256;
};

// Parses the CSV texts (named missions.csv, trials.csv, questionnaires.csv, participants.csv in messages); an
// absent file is std::nullopt. Throws InvalidInput when a text is not CSV.
Tables tables_from_csv(std::string_view missions_csv, std::optional<std::string_view> trials_csv,
                       std::optional<std::string_view> questionnaires_csv,
                       std::optional<std::string_view> participants_csv = std::nullopt);

// One output file: its path relative to the report folder ("table1.csv", "figures/exp2_agreements.svg").
struct File {
  std::string path, content;
};

struct MeasureLine {
  std::string label, text;  // "Average trust", "F(2, 46) = 14.16, p < .001, ηp² = .38"
};
struct StudySummary {
  std::string name;
  std::size_t participants = 0;
  std::vector<MeasureLine> measures;
  std::vector<std::string> notes;  // measures skipped, participants excluded, charts missing
  std::string participants_text;  // "N = 24; age 21.38 ± 2.30 (range 18–27); gender: …"; empty without participants.csv
  // The Objectives section: per objective its outcome's test ("End health (points)", "F(2, 46) = …") and its
  // estimated weight per strategy ("Estimated health weight", "non-learner 0.50 ± 0.00, …"), and its notes.
  std::vector<MeasureLine> objectives;
  std::vector<std::string> objective_notes;
};

struct Report {
  // table1.md, table1.tex, table1.csv, (with participants.csv:) participants.md, participants.tex,
  // participants.csv, then report.md, results.json, report.html, (with objective columns:) objectives.md,
  // objectives.tex, objectives.csv, objectives.json, then figures/*.svg.
  std::vector<File> files;
  nlohmann::json results;          // the array of results.json: one `stats anova --json` object per study × measure
  nlohmann::json objectives;       // the array of objectives.json: the same per study × objective measure
  std::vector<std::string> notes;  // about the data as a whole
  std::vector<StudySummary> studies;
  nlohmann::json preregistration;  // with Tables::plan: {"hypotheses": [...], "deviations": [...]}; else null

  [[nodiscard]] const std::string& file(std::string_view path) const;  // std::out_of_range when absent
  [[nodiscard]] const std::string& html() const { return file("report.html"); }
};

// The report of `tables`. Throws InvalidInput when the data do not allow it (a missing column, a malformed
// value, too few participants for an ANOVA, …), the message naming file, row and column.
Report build_report(const Tables& tables);
// build_report(tables).html(): the page the server's /api/admin/report returns.
std::string report_html(const Tables& tables);

// The JSON of a possibly undefined or infinite value: null when undefined, "inf" / "-inf" for infinities.
nlohmann::json value_json(const stats::Value& v);
// One ANOVA as JSON: the layout of `tava stats anova --json` and of results.json; each pair carries its
// intervals ("mean_difference_ci", "cohens_dz_ci": {level, lower, upper}; the latter null when d_z is infinite or
// undefined).
nlohmann::json anova_json(const stats::RmAnovaResult& r, const stats::EffectIntervals& intervals);
// The reported test (stats::reported_test) as JSON: correction, df1, df2, p and "partial_eta_squared_ci"
// ({level, lower, upper}; null when F is undefined).
nlohmann::json reported_json(const stats::ReportedTest& test, const stats::EffectIntervals& intervals);

}  // namespace tava::report

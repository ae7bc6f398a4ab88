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

namespace tava::report {

std::string detail::plain(const stats::Value& v) {
  if (!v) return "";
  if (std::isinf(*v)) return *v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", *v);
  return buf;
}

namespace {

using detail::plain;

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

// A column of missions.csv the report analyses: a Table 1 measure or a per-mission questionnaire score.
struct MeasureColumn {
  std::string column, label;
};

struct MeasureResult {
  MeasureColumn measure;
  stats::RmAnovaResult result;  // untested: only n_participants, k_levels and the conditions' descriptives
  std::vector<std::string> dropped;
  stats::ReportedTest test;  // GG corrected when Mauchly's test rejected sphericity
  std::string untested;      // why there is no ANOVA (fewer than 2 participants or strategies); empty: tested
  bool undefined_f = false;  // untested because F is 0/0 (no variance within participants): no chart
  bool descriptive = false;  // an Objectives row that is never tested (an estimated weight, its error)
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

std::string slug(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out.empty() ? "study" : out;
}

// "0.72 ± 0.14"; one value (SD undefined): "0.72 (n = 1)".
std::string mean_sd(const stats::ConditionSummary& c) {
  if (!std::isfinite(c.sd)) return stats::fixed(c.mean, 2) + " (n = " + std::to_string(c.n) + ")";
  return stats::fixed(c.mean, 2) + " ± " + stats::fixed(c.sd, 2);
}

// "F(2, 46) = 14.16, p < .001, ηp² = .38" (with the GG note when sphericity was rejected).
std::string results_sentence(const MeasureResult& m) {
  if (!m.untested.empty()) return "descriptives only: " + m.untested;
  const auto& r = m.result;
  std::string s = stats::format_f_test(m.test.df1, m.test.df2, r.anova.F, m.test.p) +
                  ", ηp² = " + stats::no_leading_zero(r.anova.partial_eta_squared, 2);
  if (m.test.greenhouse_geisser) {
    s += " (Greenhouse-Geisser corrected, ε = " + stats::no_leading_zero(r.greenhouse_geisser.epsilon, 2) +
         "; Mauchly's W = " + stats::no_leading_zero(r.mauchly.w, 2) + ", " + stats::format_p(r.mauchly.p) + ")";
  }
  return s;
}

// An Objectives row: an outcome's results sentence, or a weight's descriptives ("non-learner 0.50 ± 0.00, …").
std::string objective_sentence(const MeasureResult& m) {
  if (!m.descriptive) return results_sentence(m);
  std::string s;
  for (const auto& c : m.result.conditions) s += (s.empty() ? "" : ", ") + c.name + " " + mean_sd(c);
  return s;
}

std::string pairwise_sentence(const stats::PairwiseComparison& c) {
  return c.a + " vs " + c.b + ": M_diff = " + stats::fixed(c.mean_difference, 2) + ", t(" + stats::format_df(c.df) +
         ") = " + stats::fixed(c.t, 2) + ", Bonferroni " + stats::format_p(c.p_bonferroni) +
         ", dz = " + stats::fixed(c.cohens_dz, 2);
}

std::vector<std::string> strategies_of(const StudyReport& s) {
  for (const auto& m : s.measures) {
    std::vector<std::string> names;
    for (const auto& c : m.result.conditions) names.push_back(c.name);
    return names;
  }
  return {};
}

// Table 1's layout: a row per measure (mean ± SD per strategy, the reported test), then the notes.
stats::TextTable measures_table(std::string caption, const std::vector<std::string>& strategies,
                                const std::vector<MeasureResult>& measures, const std::vector<std::string>& notes) {
  stats::TextTable t;
  t.caption = std::move(caption);
  t.header = {"Measure"};
  for (const auto& name : strategies) t.header.push_back(name);
  for (const char* h : {"F", "p", "ηp²"}) t.header.push_back(h);
  for (const auto& m : measures) {
    std::vector<std::string> row = {m.label() + stats::significance_mark(m.test.p)};
    for (const auto& c : m.result.conditions) row.push_back(mean_sd(c));
    if (!m.untested.empty()) {
      row.resize(t.header.size(), "");
      t.rows.push_back(row);
      continue;
    }
    row.push_back("F(" + stats::format_df(m.test.df1) + ", " + stats::format_df(m.test.df2) +
                  ") = " + stats::fixed(m.result.anova.F, 2) + (m.test.greenhouse_geisser ? " †" : ""));
    const std::string p = stats::format_p(m.test.p);
    row.push_back(p.rfind("p = ", 0) == 0 ? p.substr(4) : p.substr(2));  // "< .001", ".023"
    row.push_back(stats::no_leading_zero(m.result.anova.partial_eta_squared, 2));
    while (row.size() < t.header.size()) row.emplace_back("");
    t.rows.push_back(row);
  }
  t.notes = {"* p < .05, ** p < .01, *** p < .001 (one-way repeated-measures ANOVA over strategies)."};
  if (std::any_of(measures.begin(), measures.end(), [](const auto& m) { return m.test.greenhouse_geisser; })) {
    t.notes.emplace_back(
        "† Greenhouse-Geisser corrected degrees of freedom and p: Mauchly's test rejected sphericity (p < .05).");
  }
  for (const auto& n : notes) t.notes.push_back(n);
  return t;
}

stats::TextTable table1(const StudyReport& s) {
  return measures_table(
      "Table 1. " + s.name + ": mean ± SD per measure and strategy (n = " + std::to_string(s.participants) + ")",
      strategies_of(s), s.measures, s.notes);
}

// The strategies of the Objectives table: Table 1's, else those of its first measure.
std::vector<std::string> objective_strategies(const StudyReport& s) {
  auto names = strategies_of(s);
  if (names.empty() && !s.objectives.empty()) {
    for (const auto& c : s.objectives.front().result.conditions) names.push_back(c.name);
  }
  return names;
}

stats::TextTable objectives_table(const StudyReport& s) {
  std::vector<std::string> notes = {
      "End <objective>: the amount left at the end of the mission (the paper's time: the time used); estimated "
      "weight: the robot's posterior mean after the mission, and its absolute error |estimated − true| against the "
      "simulated participant's weight (per-strategy descriptives, not tested).",
      "Performance (Table 1): each objective's percentage remaining, weighted by the participant's pre-mission "
      "preference (model.md §7)."};
  notes.insert(notes.end(), s.objective_notes.begin(), s.objective_notes.end());
  return measures_table("Objectives. " + s.name + ": mean ± SD per objective measure and strategy (n = " +
                            std::to_string(s.participants) + ")",
                        objective_strategies(s), s.objectives, notes);
}

std::string figure_bar(const MeasureResult& m) {
  stats::BarChart c;
  c.title = m.label();
  c.y_label = m.label();
  c.note = "mean ± 1 SE, n = " + std::to_string(m.result.n_participants) + "; " +
           (m.untested.empty() ? stats::format_f_test(m.test.df1, m.test.df2, m.result.anova.F, m.test.p)
                               : std::string("no ANOVA yet"));
  for (const auto& cond : m.result.conditions) {
    c.categories.push_back(cond.name);
    c.values.push_back(cond.mean);
    c.errors.push_back(std::isfinite(cond.se) ? cond.se : 0.0);
  }
  const auto index = [&](const std::string& name) {
    for (std::size_t i = 0; i < c.categories.size(); ++i) {
      if (c.categories[i] == name) return i;
    }
    return std::size_t{0};
  };
  for (const auto& pw : m.result.pairwise) {
    const std::string mark = stats::significance_mark(pw.p_bonferroni);
    if (!mark.empty()) c.brackets.push_back({index(pw.a), index(pw.b), mark});
  }
  return stats::render_svg(c);
}

std::string figure_trust(const StudyReport& s) {
  stats::LineChart c;
  c.title = "Trust over sites — " + s.name;
  c.x_label = "site";
  c.y_label = "trust report (0–1)";
  c.note = "mean over participants ± 1 SE (shaded)";
  c.width = 1000;
  c.height = 430;
  for (const auto& curve : s.trust)
    c.series.push_back(
        {curve.strategy + " (n = " + std::to_string(curve.participants) + ")", curve.site, curve.mean, curve.se});
  return stats::render_svg(c);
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

std::string html_page(const std::vector<StudyReport>& studies, const std::string& source,
                      const std::vector<std::string>& global_notes) {
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>tava report</title>\n<style>\n"
      "body{font-family:Helvetica,Arial,'DejaVu Sans',sans-serif;margin:24px "
      "auto;max-width:1100px;color:#222;line-height:1.45}\n"
      "h1{font-size:26px;margin-bottom:4px}h2{font-size:21px;border-bottom:2px solid "
      "#0072B2;padding-bottom:4px;margin-top:36px}\n"
      "h3{font-size:16px;margin-top:24px}\n"
      "table{border-collapse:collapse;margin:8px 0;font-size:14px}caption{text-align:left;font-weight:bold;padding:4px "
      "0}\n"
      "th,td{padding:5px 10px;border-bottom:1px solid #ddd}thead th{border-bottom:2px solid #444;background:#f5f7fa}\n"
      "td.r,th.r{text-align:right}td.c,th.c{text-align:center}tbody tr:nth-child(even){background:#fafafa}\n"
      ".note{font-size:12.5px;color:#555;margin:2px 0}.meta{color:#555;font-size:14px}\n"
      ".figs{display:flex;flex-wrap:wrap;gap:12px}.figs svg{border:1px solid #e5e5e5;border-radius:4px}\n"
      "ul.results li{margin:4px 0}code{background:#f2f2f2;padding:1px 4px;border-radius:3px}\n"
      "</style>\n</head>\n<body>\n";
  h += "<h1>Study report</h1>\n<p class=\"meta\">Data: <code>" + stats::html_escape(source) +
       "</code> · written by <code>tava report</code> · one-way repeated-measures ANOVAs over strategies, "
       "Mauchly's test (χ² approximation), Greenhouse-Geisser correction where sphericity is rejected (p &lt; .05), "
       "Bonferroni-adjusted paired t-tests.</p>\n";
  for (const auto& n : global_notes) h += "<p class=\"note\">" + stats::html_escape(n) + "</p>\n";
  for (const auto& s : studies) {
    h += "<h2>" + stats::html_escape(s.name) + "</h2>\n<p class=\"meta\">" + std::to_string(s.participants) +
         " participants";
    if (!s.sources.empty()) {
      std::string src;
      for (const auto& x : s.sources) src += (src.empty() ? "" : ", ") + x;
      h += " · source: " + stats::html_escape(src);
    }
    h += "</p>\n";
    if (s.participants_table) h += stats::to_html(detail::participants_text_table(*s.participants_table));
    h += stats::to_html(table1(s));
    h += "<h3>Results</h3>\n<ul class=\"results\">\n";
    if (s.participants_table) {
      h += "<li><b>Participants</b>: " + stats::html_escape(detail::participants_sentence(*s.participants_table)) +
           "</li>\n";
    }
    for (const auto& m : s.measures) {
      h += "<li><b>" + stats::html_escape(m.label()) + "</b>: " + stats::html_escape(results_sentence(m)) + "<br>";
      std::string pw;
      for (const auto& c : m.result.pairwise) pw += (pw.empty() ? "" : "; ") + pairwise_sentence(c);
      h += "<span class=\"note\">" + stats::html_escape(pw) + "</span></li>\n";
    }
    h += "</ul>\n";
    if (s.objectives_section) {
      h += "<h3>Objectives</h3>\n" + stats::to_html(objectives_table(s)) + "<ul class=\"results\">\n";
      for (const auto& m : s.objectives) {
        h += "<li><b>" + stats::html_escape(m.label()) + "</b>: " + stats::html_escape(objective_sentence(m));
        std::string pw;
        for (const auto& c : m.result.pairwise) pw += (pw.empty() ? "" : "; ") + pairwise_sentence(c);
        if (!pw.empty()) h += "<br><span class=\"note\">" + stats::html_escape(pw) + "</span>";
        h += "</li>\n";
      }
      h += "</ul>\n<div class=\"figs\">\n";
      for (const auto& f : s.objective_figures) h += f.content;
      h += "</div>\n";
    }
    h += "<h3>Figures</h3>\n<div class=\"figs\">\n";
    for (const auto& f : s.figures) h += f.content;
    h += "</div>\n";
  }
  return h + "</body>\n</html>\n";
}

std::string markdown_report(const std::vector<StudyReport>& studies, const std::vector<std::string>& global_notes) {
  std::string md = "# Study report\n\n";
  for (const auto& n : global_notes) md += "- " + n + "\n";
  for (const auto& s : studies) {
    md += "\n## " + s.name + "\n\n";
    if (s.participants_table) md += stats::to_markdown(detail::participants_text_table(*s.participants_table)) + "\n";
    md += stats::to_markdown(table1(s)) + "\n### Results\n\n";
    if (s.participants_table)
      md += "- **Participants**: " + detail::participants_sentence(*s.participants_table) + "\n";
    for (const auto& m : s.measures) {
      md += "- **" + m.label() + "**: " + results_sentence(m) + "\n";
      for (const auto& c : m.result.pairwise) md += "  - " + pairwise_sentence(c) + "\n";
    }
    if (s.objectives_section) {
      md += "\n### Objectives\n\n" + stats::to_markdown(objectives_table(s)) + "\n";
      for (const auto& m : s.objectives) {
        md += "- **" + m.label() + "**: " + objective_sentence(m) + "\n";
        for (const auto& c : m.result.pairwise) md += "  - " + pairwise_sentence(c) + "\n";
      }
      if (!s.objective_figures.empty()) md += "\n";
      for (const auto& f : s.objective_figures) md += "![" + f.path + "](figures/" + f.path + ")\n";
    }
    md += "\n### Figures\n\n";
    for (const auto& f : s.figures) md += "![" + f.path + "](figures/" + f.path + ")\n";
  }
  return md;
}

// Table 1 (or the Objectives table) as CSV: one file for every study (a study column), means and SDs per
// strategy, the reported test.
std::string measures_csv(const std::vector<StudyReport>& studies, bool objectives) {
  stats::TextTable csv;
  for (const auto& s : studies) {
    if (csv.header.empty()) {
      csv.header = {"study", "measure"};
      for (const auto& name : objectives ? objective_strategies(s) : strategies_of(s)) {
        csv.header.push_back(name + " mean");
        csv.header.push_back(name + " sd");
      }
      for (const char* h : {"n", "correction", "df1", "df2", "F", "p", "partial_eta_squared", "mark"})
        csv.header.push_back(h);
    }
    for (const auto& m : objectives ? s.objectives : s.measures) {
      std::vector<std::string> row = {s.name, m.column()};
      for (const auto& c : m.result.conditions) {
        row.push_back(plain(c.mean));
        row.push_back(plain(finite_or_null(c.sd)));
      }
      if (!m.untested.empty()) {
        row.resize(csv.header.size() - 8);
        row.push_back(std::to_string(m.result.n_participants));
        row.resize(csv.header.size());
        csv.rows.push_back(row);
        continue;
      }
      row.insert(row.end(),
                 {std::to_string(m.result.n_participants), m.test.greenhouse_geisser ? "greenhouse-geisser" : "none",
                  plain(m.test.df1), plain(m.test.df2), plain(m.result.anova.F), plain(m.test.p),
                  plain(m.result.anova.partial_eta_squared), stats::significance_mark(m.test.p)});
      row.resize(csv.header.size());
      csv.rows.push_back(row);
    }
  }
  return stats::to_csv(csv);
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
  MeasureResult m{measure, {}, {}, {}, {}};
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
  MeasureResult m{measure, stats::rm_anova(data.data), data.dropped, {}, {}};
  m.test = stats::reported_test(m.result);
  if (!m.dropped.empty()) {
    notes.push_back(label + ": " + std::to_string(m.dropped.size()) +
                    " participant(s) without a value for every strategy excluded (listwise).");
  }
  auto j = anova_json(m.result);
  j["study"] = name;
  j["measure"] = column;
  j["reported"] = {{"correction", m.test.greenhouse_geisser ? "greenhouse-geisser" : "none"},
                   {"df1", m.test.df1},
                   {"df2", m.test.df2},
                   {"text", results_sentence(m)}};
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
  MeasureResult m{measure, {}, {}, {}, {}};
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
    const bool used = schema.paper() && ends[k] == "time_used_s";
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

}  // namespace

std::vector<Objective> objectives_of(const study::Task& task) {
  std::vector<Objective> out;
  for (const auto& o : task.objectives) out.push_back({o.id, o.label, o.unit});
  return out;
}

Tables tables_from_csv(std::string_view missions_csv, std::optional<std::string_view> trials_csv,
                       std::optional<std::string_view> questionnaires_csv,
                       std::optional<std::string_view> participants_csv) {
  try {
    Tables t;
    t.missions = stats::parse_csv(missions_csv, "missions.csv");
    if (trials_csv) t.trials = stats::parse_csv(*trials_csv, "trials.csv");
    if (questionnaires_csv) t.questionnaires = stats::parse_csv(*questionnaires_csv, "questionnaires.csv");
    if (participants_csv) t.participants = stats::parse_csv(*participants_csv, "participants.csv");
    return t;
  } catch (const stats::DataError& e) {
    throw InvalidInput(e.what());
  }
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
  try {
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
  } catch (const stats::DataError& e) {
    throw InvalidInput(e.what());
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

nlohmann::json anova_json(const stats::RmAnovaResult& r) {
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
  for (const auto& c : r.pairwise) {
    pairwise.push_back({{"a", c.a},
                        {"b", c.b},
                        {"mean_difference", c.mean_difference},
                        {"sd_difference", c.sd_difference},
                        {"t", value_json(c.t)},
                        {"df", c.df},
                        {"p", value_json(c.p)},
                        {"p_bonferroni", value_json(c.p_bonferroni)},
                        {"cohens_dz", value_json(c.cohens_dz)}});
  }
  return doc;
}

}  // namespace tava::report

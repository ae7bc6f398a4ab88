// The report's rendering: results sentences, Table 1 and the Objectives table, SVG charts, report.md,
// report.html and the CSV tables (analysis.hpp).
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
#include "tava/stats/descriptives.hpp"
#include "tava/stats/error.hpp"
#include "tava/stats/format.hpp"
#include "tava/stats/svg.hpp"
#include "tava/stats/table.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/measures.hpp"
#include "tava/study/task.hpp"

namespace tava::report::detail {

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

std::string percent(double level) {
  return std::to_string(static_cast<int>(std::lround(level * 100))) + "%";
}

// "[.21, .50]": ηp²'s interval (kEtaSquaredConfidence); empty when there is none.
std::string eta_interval(const MeasureResult& m) {
  const auto& ci = m.intervals.partial_eta_squared;
  if (!ci) return "";
  return "[" + stats::no_leading_zero(ci->lower, 2) + ", " + stats::no_leading_zero(ci->upper, 2) + "]";
}

// "F(2, 46) = 14.16, p < .001, ηp² = .38, 90% CI [.21, .50]" (with the GG note when sphericity was rejected).
std::string results_sentence(const MeasureResult& m) {
  if (!m.untested.empty()) return "descriptives only: " + m.untested;
  const auto& r = m.result;
  std::string s = stats::format_f_test(m.test.df1, m.test.df2, r.anova.F, m.test.p) +
                  ", ηp² = " + stats::no_leading_zero(r.anova.partial_eta_squared, 2);
  if (m.intervals.partial_eta_squared) s += ", " + percent(stats::kEtaSquaredConfidence) + " CI " + eta_interval(m);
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

// "a vs b: M_diff = 0.12, 95% CI [0.05, 0.19], t(23) = 3.40, Bonferroni p = .007, dz = 0.69, 95% CI [0.24, 1.13]".
std::vector<std::string> pairwise_sentences(const MeasureResult& m) {
  const auto interval = [](const stats::Interval& i) {
    return ", " + percent(stats::kPairwiseConfidence) + " CI [" + stats::fixed(i.lower, 2) + ", " +
           stats::fixed(i.upper, 2) + "]";
  };
  std::vector<std::string> out;
  for (std::size_t i = 0; i < m.result.pairwise.size(); ++i) {
    const auto& c = m.result.pairwise[i];
    const auto& ci = m.intervals.pairwise.at(i);
    out.push_back(c.a + " vs " + c.b + ": M_diff = " + stats::fixed(c.mean_difference, 2) +
                  interval(ci.mean_difference) + ", t(" + stats::format_df(c.df) + ") = " + stats::fixed(c.t, 2) +
                  ", Bonferroni " + stats::format_p(c.p_bonferroni) + ", dz = " + stats::fixed(c.cohens_dz, 2) +
                  (ci.cohens_dz ? interval(*ci.cohens_dz) : ""));
  }
  return out;
}

// Table 1's layout: a row per measure (mean ± SD per strategy, the reported test), then the notes.
stats::TextTable measures_table(std::string caption, const std::vector<std::string>& strategies,
                                const std::vector<MeasureResult>& measures, const std::vector<std::string>& notes) {
  stats::TextTable t;
  t.caption = std::move(caption);
  t.header = {"Measure"};
  for (const auto& name : strategies) t.header.push_back(name);
  for (const std::string& h :
       {std::string("F"), std::string("p"), std::string("ηp²"), "ηp² " + percent(stats::kEtaSquaredConfidence) + " CI"})
    t.header.push_back(h);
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
    row.push_back(eta_interval(m));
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
      for (const auto& c : pairwise_sentences(m)) pw += (pw.empty() ? "" : "; ") + c;
      h += "<span class=\"note\">" + stats::html_escape(pw) + "</span></li>\n";
    }
    h += "</ul>\n";
    if (s.objectives_section) {
      h += "<h3>Objectives</h3>\n" + stats::to_html(objectives_table(s)) + "<ul class=\"results\">\n";
      for (const auto& m : s.objectives) {
        h += "<li><b>" + stats::html_escape(m.label()) + "</b>: " + stats::html_escape(objective_sentence(m));
        std::string pw;
        for (const auto& c : pairwise_sentences(m)) pw += (pw.empty() ? "" : "; ") + c;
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
      for (const auto& c : pairwise_sentences(m)) md += "  - " + c + "\n";
    }
    if (s.objectives_section) {
      md += "\n### Objectives\n\n" + stats::to_markdown(objectives_table(s)) + "\n";
      for (const auto& m : s.objectives) {
        md += "- **" + m.label() + "**: " + objective_sentence(m) + "\n";
        for (const auto& c : pairwise_sentences(m)) md += "  - " + c + "\n";
      }
      if (!s.objective_figures.empty()) md += "\n";
      for (const auto& f : s.objective_figures) md += "![" + f.path + "](figures/" + f.path + ")\n";
    }
    md += "\n### Figures\n\n";
    for (const auto& f : s.figures) md += "![" + f.path + "](figures/" + f.path + ")\n";
  }
  return md;
}

std::string interval_bound(const MeasureResult& m, double stats::Interval::*bound) {
  return m.intervals.partial_eta_squared ? plain(*m.intervals.partial_eta_squared.*bound) : "";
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
      for (const char* h : {"n", "correction", "df1", "df2", "F", "p", "partial_eta_squared",
                            "partial_eta_squared_ci_lower", "partial_eta_squared_ci_upper", "mark"})
        csv.header.push_back(h);
    }
    for (const auto& m : objectives ? s.objectives : s.measures) {
      std::vector<std::string> row = {s.name, m.column()};
      for (const auto& c : m.result.conditions) {
        row.push_back(plain(c.mean));
        row.push_back(plain(finite_or_null(c.sd)));
      }
      if (!m.untested.empty()) {
        row.resize(csv.header.size() - 10);
        row.push_back(std::to_string(m.result.n_participants));
        row.resize(csv.header.size());
        csv.rows.push_back(row);
        continue;
      }
      row.insert(row.end(),
                 {std::to_string(m.result.n_participants), m.test.greenhouse_geisser ? "greenhouse-geisser" : "none",
                  plain(m.test.df1), plain(m.test.df2), plain(m.result.anova.F), plain(m.test.p),
                  plain(m.result.anova.partial_eta_squared), interval_bound(m, &stats::Interval::lower),
                  interval_bound(m, &stats::Interval::upper), stats::significance_mark(m.test.p)});
      row.resize(csv.header.size());
      csv.rows.push_back(row);
    }
  }
  return stats::to_csv(csv);
}

}  // namespace tava::report::detail

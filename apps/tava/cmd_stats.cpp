// `tava stats anova`: one-way repeated-measures ANOVA of a long-format CSV (libs/stats).
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "tava/core/error.hpp"
#include "tava/report/report.hpp"
#include "tava/stats/csv.hpp"
#include "tava/stats/error.hpp"
#include "tava/stats/format.hpp"
#include "tava/stats/rm_anova.hpp"

namespace tava::cli {

namespace {

std::string num(const stats::Value& v, int digits = 4) {
  return stats::fixed(v, digits);
}

std::string pad(std::string s, std::size_t width) {
  // Pads by code points so that "η" and "−" count once.
  std::size_t points = 0;
  for (unsigned char ch : s) points += (ch & 0xC0) != 0x80;
  if (points < width) s.append(width - points, ' ');
  return s;
}

void print_human(const stats::RmAnovaResult& r, const std::string& file, const std::string& within,
                 const std::string& dv) {
  const auto& a = r.anova;
  std::cout << "One-way repeated-measures ANOVA of '" << dv << "' by '" << within << "' in " << file << "\n"
            << "  " << r.n_participants << " participants, " << r.k_levels << " levels\n\n"
            << "ANOVA (sphericity assumed)\n"
            << "  " << stats::format_f_test(a.df1, a.df2, a.F, a.p) << "   (F = " << num(a.F, 6)
            << ", p = " << num(a.p, 6) << ")\n"
            << "  SS effect " << num(a.ss_effect, 6) << ", SS error " << num(a.ss_error, 6) << ", SS subjects "
            << num(a.ss_subjects, 6) << "\n"
            << "  MS effect " << num(a.ms_effect, 6) << ", MS error " << num(a.ms_error, 6) << "\n"
            << "  partial eta squared " << num(a.partial_eta_squared) << ", generalized eta squared "
            << num(a.generalized_eta_squared) << "\n\n";
  std::cout << "Mauchly's test of sphericity (chi-square approximation)\n";
  if (r.mauchly.w) {
    std::cout << "  W = " << num(r.mauchly.w) << ", chi-square(" << num(r.mauchly.df, 0)
              << ") = " << num(r.mauchly.chi_square) << ", " << stats::format_p(r.mauchly.p)
              << " (p = " << num(r.mauchly.p, 6) << ")\n";
  } else {
    std::cout << "  undefined"
              << (r.k_levels == 2 ? " (2 levels: sphericity holds trivially)" : " (no within-subject variance)")
              << "\n";
  }
  const auto corrected = [&](const char* name, const stats::CorrectedTest& t, bool raw) {
    std::cout << "  " << name << ": epsilon = " << num(t.epsilon);
    if (raw) std::cout << " (uncapped " << num(t.epsilon_raw) << ")";
    if (t.df1 && t.df2) {
      std::cout << ", " << stats::format_f_test(*t.df1, *t.df2, a.F, t.p) << " (p = " << num(t.p, 6) << ")";
    } else {
      std::cout << ", " << stats::format_p(t.p);
    }
    std::cout << "\n";
  };
  std::cout << "\nCorrections\n";
  corrected("Greenhouse-Geisser", r.greenhouse_geisser, false);
  corrected("Huynh-Feldt", r.huynh_feldt, true);

  std::size_t w = 9;
  for (const auto& c : r.conditions) w = std::max(w, c.name.size() + 2);
  std::cout << "\nConditions\n  " << pad("level", w) << pad("n", 6) << pad("mean", 14) << pad("sd", 14) << "se\n";
  for (const auto& c : r.conditions) {
    std::cout << "  " << pad(c.name, w) << pad(std::to_string(c.n), 6) << pad(num(c.mean, 6), 14)
              << pad(num(c.sd, 6), 14) << num(c.se, 6) << "\n";
  }
  std::cout << "\nPairwise paired t-tests (Bonferroni over " << r.pairwise.size() << " comparisons)\n";
  for (const auto& c : r.pairwise) {
    std::cout << "  " << c.a << " − " << c.b << ": mean difference " << num(c.mean_difference) << " (sd "
              << num(c.sd_difference) << "), t(" << stats::format_df(c.df) << ") = " << num(c.t) << ", p = " << num(c.p)
              << ", Bonferroni p = " << num(c.p_bonferroni) << ", dz = " << num(c.cohens_dz) << "\n";
  }
}

}  // namespace

void add_stats_command(CLI::App& app) {
  auto* stats_cmd = app.add_subcommand("stats", "statistics of study data");
  stats_cmd->require_subcommand(1);

  struct Options {
    std::string file, subject, within, dv;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = stats_cmd->add_subcommand(
      "anova",
      "one-way repeated-measures ANOVA of a long-format CSV (one row per participant x level), with Mauchly's test, "
      "Greenhouse-Geisser and Huynh-Feldt corrections and Bonferroni-adjusted paired t-tests.\n"
      "JSON values: undefined quantities (0/0, e.g. Mauchly's test with 2 levels, F when all values are equal) "
      "are null; infinite ones (e.g. t of a constant non-zero difference) are the strings \"inf\" / \"-inf\"; "
      "their p-value is then 0. HF epsilon is min(1, epsilon_raw), epsilon_raw = (n p GG - 2) / (p (n - 1 - p GG)), "
      "p = k - 1 (car/afex).");
  cmd->add_option("FILE", opt->file, "CSV file (RFC 4180, header row, '.' decimals)")->required();
  cmd->add_option("--subject", opt->subject, "column naming the participant")->required();
  cmd->add_option("--within", opt->within, "column naming the level of the within-subject factor")->required();
  cmd->add_option("--dv", opt->dv, "column of the dependent variable (numbers)")->required();
  cmd->add_flag("--json", opt->json, "print JSON (see above for null and \"inf\")");
  cmd->callback([opt] {
    const auto table = stats::read_csv(opt->file);
    const auto data = stats::to_wide(table, {opt->subject, opt->within, opt->dv, {}, false});
    const stats::RmAnovaResult result = stats::rm_anova(data.data);
    const stats::ReportedTest test = stats::reported_test(result);
    const stats::EffectIntervals intervals = stats::effect_intervals(result, test);
    nlohmann::json doc = report::anova_json(result, intervals);
    doc["reported"] = report::reported_json(test, intervals);
    doc["parameters"] = {{"file", opt->file}, {"subject", opt->subject}, {"within", opt->within}, {"dv", opt->dv}};
    emit(opt->json, doc, [&] { print_human(result, opt->file, opt->within, opt->dv); });
  });
}

}  // namespace tava::cli

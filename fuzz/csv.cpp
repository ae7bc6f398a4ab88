// Fuzz target: the statistics command's input path, as `tava stats anova` runs it: tava::stats::parse_csv, then
// to_wide (long → wide) and rm_anova. tava::stats::DataError is the documented answer to bad data. The columns
// are the first three of the header (subject, within, dv), as the seeds (tests/stats/fixtures) have them; each
// table is reshaped twice: strictly, and with listwise deletion and a level order.
// Property checked: rm_anova's contract "nothing is NaN" (rm_anova.hpp).
#include "tava/stats/csv.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "tava/stats/error.hpp"
#include "tava/stats/rm_anova.hpp"

namespace {

void check(const tava::stats::Value& v, const char* what) {
  if (v && std::isnan(*v)) {
    std::fprintf(stderr, "rm_anova: %s is NaN (contract: a defined Value is never NaN)\n", what);
    std::abort();
  }
}
void check(double v, const char* what) {
  if (std::isnan(v)) {
    std::fprintf(stderr, "rm_anova: %s is NaN (contract: nothing is NaN)\n", what);
    std::abort();
  }
}

void analyse(const tava::stats::CsvTable& table, const tava::stats::LongFormat& format) {
  tava::stats::LongData wide;
  try {
    wide = tava::stats::to_wide(table, format);
  } catch (const tava::stats::DataError&) {
    return;
  }
  tava::stats::RmAnovaResult r;
  try {
    r = tava::stats::rm_anova(wide.data);
  } catch (const tava::stats::DataError&) {
    return;
  }
  const auto& a = r.anova;
  check(a.F, "F"), check(a.p, "p"), check(a.df1, "df1"), check(a.df2, "df2");
  check(a.ss_effect, "ss_effect"), check(a.ss_error, "ss_error"), check(a.ss_subjects, "ss_subjects");
  check(a.ms_effect, "ms_effect"), check(a.ms_error, "ms_error");
  check(a.partial_eta_squared, "partial eta²"), check(a.generalized_eta_squared, "generalized eta²");
  check(r.mauchly.w, "Mauchly W"), check(r.mauchly.chi_square, "Mauchly chi²"), check(r.mauchly.df, "Mauchly df");
  check(r.mauchly.p, "Mauchly p");
  for (const auto* c : {&r.greenhouse_geisser, &r.huynh_feldt}) {
    check(c->epsilon, "epsilon"), check(c->epsilon_raw, "epsilon_raw");
    check(c->df1, "corrected df1"), check(c->df2, "corrected df2"), check(c->p, "corrected p");
  }
  for (const auto& c : r.conditions) check(c.mean, "mean"), check(c.sd, "sd"), check(c.se, "se");
  for (const auto& c : r.pairwise) {
    check(c.mean_difference, "mean difference"), check(c.sd_difference, "sd difference"), check(c.t, "t");
    check(c.df, "pairwise df"), check(c.p, "pairwise p"), check(c.p_bonferroni, "Bonferroni p");
    check(c.cohens_dz, "Cohen's dz");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  tava::stats::CsvTable table;
  try {
    table = tava::stats::parse_csv(text, "fuzz.csv");
  } catch (const tava::stats::DataError&) {
    return 0;
  }
  if (table.num_columns() < 3) return 0;
  const auto& h = table.header();
  analyse(table, {h[0], h[1], h[2], {}, false});
  tava::stats::LongFormat lenient{h[0], h[1], h[2], {}, true};
  for (std::size_t row = table.num_rows(); row-- > 0 && lenient.level_order.size() < 2;) {
    lenient.level_order.push_back(table.at(row, 1));
  }
  analyse(table, lenient);
  return 0;
}

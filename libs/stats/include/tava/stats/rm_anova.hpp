// One-way repeated-measures ANOVA: one within-subject factor with k >= 2 levels, every participant
// measured once at every level. The numbers are those R (afex::aov_ez, car), SPSS, JASP and pingouin report:
//
//   SS_effect   = n Σ_j (m_.j − m)²,  SS_subjects = k Σ_i (m_i. − m)²,
//   SS_error    = Σ_ij (y_ij − m_i. − m_.j + m)²,  df1 = k − 1, df2 = (n − 1)(k − 1),  F = MS_effect / MS_error
//   partial η²  = SS_effect / (SS_effect + SS_error)
//   generalized η² (Olejnik & Algina 2003, all-within design) = SS_effect / (SS_effect + SS_subjects + SS_error)
//
// Sphericity, with p = k − 1 and S the p × p covariance matrix of orthonormal contrasts of the levels
// (eigenvalues λ):
//   Mauchly's W = Π λ / (Σ λ / p)^p;  χ² = −(n − 1 − (2p² + p + 2) / (6p)) ln W,  df = p(p + 1)/2 − 1,
//     p from the χ² upper tail (the approximation SPSS and pingouin print; car prints an exact-ish p).
//   Greenhouse-Geisser ε = (Σ λ)² / (p Σ λ²), in [1/p, 1].
//   Huynh-Feldt ε_raw = (n p ε_GG − 2) / (p (n − 1 − p ε_GG)) — the formula of car ≥ 3.0 (R afex), which for
//     a design without between-subject groups equals both the original Huynh-Feldt (1976) and the
//     Lecoutre (1991) corrected one; ε = min(1, ε_raw) is used for the corrected test.
// Pairwise comparisons: paired t-tests, each pair with its own difference SD; df = n − 1,
//   t = mean(d) / (sd(d) / √n), Cohen's d_z = mean(d) / sd(d), Bonferroni p = min(1, p · k(k − 1)/2).
//
// Degenerate data. A quantity that is mathematically infinite is +/-infinity (e.g. F when SS_error = 0 <
// SS_effect, t for a constant non-zero difference; its p is 0). A quantity that is mathematically undefined
// (0/0, e.g. F when SS_effect = SS_error = 0, Mauchly's test when k = 2) is std::nullopt. Nothing is NaN.
// Sums of squares and SDs below 1e-12 of the data's scale (the largest |y − m|) are rounding residue and are
// set to exactly 0, so that e.g. a constant difference gives t = ∞ rather than 1e16.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "tava/stats/csv.hpp"
#include "tava/stats/effect_sizes.hpp"

namespace tava::stats {

// A value that may be undefined (nullopt). When defined it is never NaN but may be +/-infinity.
using Value = std::optional<double>;

// n participants × k levels, row-major: value(i, j) is participant i at level j.
struct WideData {
  std::vector<std::string> participants;
  std::vector<std::string> levels;
  std::vector<double> values;

  [[nodiscard]] std::size_t n() const noexcept { return participants.size(); }
  [[nodiscard]] std::size_t k() const noexcept { return levels.size(); }
  [[nodiscard]] double value(std::size_t i, std::size_t j) const { return values[i * levels.size() + j]; }
};

struct LongFormat {
  std::string subject;  // column naming the participant
  std::string within;   // column naming the level of the within-subject factor
  std::string dv;       // column of the dependent variable
  // Levels listed here come first, in this order (those absent from the data are ignored); the other levels
  // follow in order of first appearance. Participants keep their order of first appearance.
  std::vector<std::string> level_order;
  // false: a missing dv value (empty or NA) is an error naming the row. true: participants with a missing
  // value are dropped (listwise deletion, as afex does) and listed in LongData::dropped.
  bool drop_incomplete = false;
};

struct LongData {
  WideData data;
  std::vector<std::string> dropped;  // participants dropped for a missing value (drop_incomplete only)
};

// Reshapes long data (one row per participant × level) into WideData. Throws DataError naming the row or
// participant for: a missing column, an empty participant or level, a non-numeric value, a duplicate
// participant × level row, a participant without a row for some level, fewer than 2 levels or participants.
LongData to_wide(const CsvTable& table, const LongFormat& format);

// Checks the shape of wide data (≥ 2 levels, ≥ 2 participants, n·k finite values within ±1e100, so that
// sums of squares cannot overflow); throws DataError.
void validate(const WideData& data);

struct AnovaTable {
  Value F;
  double df1 = 0, df2 = 0;
  Value p;
  double ss_effect = 0, ss_error = 0, ss_subjects = 0, ms_effect = 0, ms_error = 0;
  Value partial_eta_squared, generalized_eta_squared;
};

struct MauchlyTest {  // all undefined for k = 2 (sphericity holds trivially)
  Value w, chi_square, df, p;
};

struct CorrectedTest {
  Value epsilon;      // GG: in [1/p, 1]; HF: min(1, epsilon_raw)
  Value epsilon_raw;  // HF only: uncapped (GG: same as epsilon)
  Value df1, df2, p;
};

struct ConditionSummary {
  std::string name;
  std::size_t n = 0;
  double mean = 0, sd = 0, se = 0;
};

struct PairwiseComparison {
  std::string a, b;
  double mean_difference = 0;  // mean(a − b)
  double sd_difference = 0;
  Value t;
  double df = 0;
  Value p, p_bonferroni, cohens_dz;
};

struct RmAnovaResult {
  std::size_t n_participants = 0, k_levels = 0;
  AnovaTable anova;
  MauchlyTest mauchly;
  CorrectedTest greenhouse_geisser, huynh_feldt;
  std::vector<ConditionSummary> conditions;
  std::vector<PairwiseComparison> pairwise;  // pairs (0,1), (0,2), …, (1,2), … in level order
};

// Runs the analysis; throws DataError when validate() fails.
RmAnovaResult rm_anova(const WideData& data);

// The test to report, the rule of Bhat et al. (HRI 2024): Greenhouse-Geisser corrected degrees of freedom and
// p "whenever a measure failed Mauchly's test of sphericity", i.e. Mauchly's p < kSphericityAlpha (.05, fixed:
// it is not the significance level of the effect); the uncorrected ANOVA otherwise (and for k = 2).
// `tava report` (Table 1, results) and `tava power` (libs/sim) both decide here.
inline constexpr double kSphericityAlpha = 0.05;
struct ReportedTest {
  bool greenhouse_geisser = false;  // Mauchly rejected sphericity: df and p are GG corrected
  double df1 = 0, df2 = 0;
  Value p;
};
ReportedTest reported_test(const RmAnovaResult& result);

// The effect sizes' intervals (effect_sizes.hpp), apart from rm_anova and reported_test because a power
// simulation runs those thousands of times without them.
//   ηp²: two-sided kEtaSquaredConfidence (90%) on the reported test's F and df (ηp² itself does not change with
//     ε; on spherical data these are R's effectsize::eta_squared(afex model, ci = 0.9, alternative =
//     "two.sided")). Its lower bound is effectsize's default one-sided 95% bound: > 0 exactly when p < .05.
//   Pairs: two-sided kPairwiseConfidence (95%), not adjusted for multiplicity: the mean difference's
//     mean(d) ± t_{(1+c)/2, n−1} sd(d) / √n (R's t.test(paired = TRUE)); d_z's by the noncentral t
//     (R's effectsize::cohens_d(paired = TRUE)).
inline constexpr double kEtaSquaredConfidence = 0.90;
inline constexpr double kPairwiseConfidence = 0.95;
struct PairwiseIntervals {
  Interval mean_difference;           // [m, m] when sd(d) = 0
  std::optional<Interval> cohens_dz;  // absent when d_z is infinite or undefined (sd(d) = 0)
};
struct EffectIntervals {
  std::optional<Interval> partial_eta_squared;  // absent when F is undefined; [1, 1] when F is infinite
  std::vector<PairwiseIntervals> pairwise;      // parallel to RmAnovaResult::pairwise
};
EffectIntervals effect_intervals(const RmAnovaResult& result, const ReportedTest& test);

}  // namespace tava::stats

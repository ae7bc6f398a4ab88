// Known answers (a published SPSS example), degenerate data, properties and data errors of rm_anova().
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tava/stats/csv.hpp"
#include "tava/stats/error.hpp"
#include "tava/stats/rm_anova.hpp"

namespace {

using tava::stats::DataError;
using tava::stats::rm_anova;
using tava::stats::WideData;

WideData wide(std::size_t k, std::vector<double> values) {
  WideData d;
  for (std::size_t j = 0; j < k; ++j) d.levels.push_back(std::string("L").append(std::to_string(j + 1)));
  for (std::size_t i = 0; i < values.size() / k; ++i)
    d.participants.push_back(std::string("p").append(std::to_string(i + 1)));
  d.values = std::move(values);
  return d;
}

// Rounds to the digits a published table prints.
double round_to(double v, int decimals) {
  const double f = std::pow(10.0, decimals);
  return std::round(v * f) / f;
}

// Published worked example: UCLA Academic Technology Services, "SPSS Code Fragment: Repeated measures ANOVA",
// Example 1 ("Table 1, page 264"), http://www.ats.ucla.edu/stat/spss/code/rep_anova_sig.htm — SPSS GLM output
// "Tests of Within-Subjects Effects" for 5 subjects × 3 conditions. The same data's SPSS Mauchly table is
// printed at http://phonetics.linguistics.ucla.edu/facilities/statistics/spss.htm (W .424, Approx.
// Chi-Square 2.578, df 2, epsilon GG .634, HF .795, lower bound .500).
TEST(PublishedExample, UclaSpssRepeatedMeasuresTable) {
  const auto r = rm_anova(wide(3, {100, 90, 130, 90, 100, 100, 110, 110, 109, 100, 90, 109, 100, 100, 130}));
  // Sphericity Assumed row: SS 928.533, df 2, MS 464.267, F 4.725, Sig .044; error SS 786.133, df 8, MS 98.267.
  EXPECT_DOUBLE_EQ(round_to(r.anova.ss_effect, 3), 928.533);
  EXPECT_DOUBLE_EQ(r.anova.df1, 2.0);
  EXPECT_DOUBLE_EQ(round_to(r.anova.ms_effect, 3), 464.267);
  EXPECT_DOUBLE_EQ(round_to(*r.anova.F, 3), 4.725);
  EXPECT_DOUBLE_EQ(round_to(*r.anova.p, 3), 0.044);
  EXPECT_DOUBLE_EQ(round_to(r.anova.ss_error, 3), 786.133);
  EXPECT_DOUBLE_EQ(r.anova.df2, 8.0);
  EXPECT_DOUBLE_EQ(round_to(r.anova.ms_error, 3), 98.267);
  // Greenhouse-Geisser row: df 1.269, MS 731.910, Sig .077; error df 5.075, MS 154.916.
  EXPECT_DOUBLE_EQ(round_to(*r.greenhouse_geisser.df1, 3), 1.269);
  EXPECT_DOUBLE_EQ(round_to(r.anova.ss_effect / *r.greenhouse_geisser.df1, 3), 731.910);
  EXPECT_DOUBLE_EQ(round_to(*r.greenhouse_geisser.p, 3), 0.077);
  EXPECT_DOUBLE_EQ(round_to(*r.greenhouse_geisser.df2, 3), 5.075);
  EXPECT_DOUBLE_EQ(round_to(r.anova.ss_error / *r.greenhouse_geisser.df2, 3), 154.916);
  // Huynh-Feldt row: df 1.590, MS 583.935, Sig .060; error df 6.361, MS 123.596.
  EXPECT_DOUBLE_EQ(round_to(*r.huynh_feldt.df1, 3), 1.590);
  EXPECT_DOUBLE_EQ(round_to(r.anova.ss_effect / *r.huynh_feldt.df1, 3), 583.935);
  EXPECT_DOUBLE_EQ(round_to(*r.huynh_feldt.p, 3), 0.060);
  EXPECT_DOUBLE_EQ(round_to(*r.huynh_feldt.df2, 3), 6.361);
  EXPECT_DOUBLE_EQ(round_to(r.anova.ss_error / *r.huynh_feldt.df2, 3), 123.596);
  // Mauchly's test and epsilons.
  EXPECT_DOUBLE_EQ(round_to(*r.mauchly.w, 3), 0.424);
  EXPECT_DOUBLE_EQ(round_to(*r.mauchly.chi_square, 3), 2.578);
  EXPECT_DOUBLE_EQ(*r.mauchly.df, 2.0);
  EXPECT_DOUBLE_EQ(round_to(*r.greenhouse_geisser.epsilon, 3), 0.634);
  EXPECT_DOUBLE_EQ(round_to(*r.huynh_feldt.epsilon, 3), 0.795);
  // Means 100, 98, 115.6.
  EXPECT_DOUBLE_EQ(r.conditions[0].mean, 100.0);
  EXPECT_DOUBLE_EQ(r.conditions[1].mean, 98.0);
  EXPECT_NEAR(r.conditions[2].mean, 115.6, 1e-12);
}

// Hand-solvable: 2 participants × 2 levels. Differences 2 and 4: mean 3, sd √2, t = 3/(√2/√2) = 3, df 1.
TEST(KnownAnswer, TwoByTwoByHand) {
  const auto r = rm_anova(wide(2, {1, 3, 2, 6}));
  // Grand mean 3; level means 1.5, 4.5 → SS_effect = 2·(1.5² + 1.5²) = 9; subject means 2, 4 → SS_subj = 2·2 = 4;
  // SS_total = 4 + 0 + 1 + 9 = 14 → SS_error = 1. F = 9 / 1 = 9 = t².
  EXPECT_NEAR(r.anova.ss_effect, 9.0, 1e-12);
  EXPECT_NEAR(r.anova.ss_subjects, 4.0, 1e-12);
  EXPECT_NEAR(r.anova.ss_error, 1.0, 1e-12);
  EXPECT_NEAR(*r.anova.F, 9.0, 1e-12);
  EXPECT_NEAR(*r.pairwise[0].t, -3.0, 1e-12);  // L1 − L2
  EXPECT_NEAR(r.pairwise[0].sd_difference, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(*r.anova.p, *r.pairwise[0].p, 1e-12);
  // t(1) two-sided p for |t| = 3: 1 − 2·atan(3)/π.
  EXPECT_NEAR(*r.pairwise[0].p, 1.0 - 2.0 * std::atan(3.0) / M_PI, 1e-12);
  EXPECT_NEAR(*r.anova.partial_eta_squared, 0.9, 1e-12);
  EXPECT_NEAR(*r.anova.generalized_eta_squared, 9.0 / 14.0, 1e-12);
}

TEST(Degenerate, ConstantDifferenceGivesInfiniteT) {
  // Every participant is exactly 0.1 higher at L2: SS_error = 0 < SS_effect.
  const auto r = rm_anova(wide(2, {0.3, 0.4, 1.7, 1.8, 0.2, 0.3}));
  ASSERT_TRUE(r.anova.F.has_value());
  EXPECT_TRUE(std::isinf(*r.anova.F));
  EXPECT_EQ(*r.anova.p, 0.0);
  EXPECT_EQ(r.anova.ss_error, 0.0);
  EXPECT_EQ(*r.pairwise[0].t, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(*r.pairwise[0].cohens_dz, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(*r.pairwise[0].p, 0.0);
  EXPECT_EQ(r.pairwise[0].sd_difference, 0.0);
  EXPECT_EQ(*r.anova.partial_eta_squared, 1.0);
}

TEST(Degenerate, AllValuesEqualIsUndefinedNotNaN) {
  const auto r = rm_anova(wide(3, {5, 5, 5, 5, 5, 5, 5, 5, 5}));
  EXPECT_FALSE(r.anova.F.has_value());
  EXPECT_FALSE(r.anova.p.has_value());
  EXPECT_FALSE(r.anova.partial_eta_squared.has_value());
  EXPECT_FALSE(r.anova.generalized_eta_squared.has_value());
  EXPECT_FALSE(r.mauchly.w.has_value());
  EXPECT_FALSE(r.greenhouse_geisser.epsilon.has_value());
  EXPECT_FALSE(r.greenhouse_geisser.p.has_value());
  for (const auto& c : r.pairwise) {
    EXPECT_FALSE(c.t.has_value());
    EXPECT_FALSE(c.p.has_value());
    EXPECT_FALSE(c.p_bonferroni.has_value());
    EXPECT_EQ(c.mean_difference, 0.0);
  }
  for (const auto& c : r.conditions) EXPECT_EQ(c.sd, 0.0);
}

TEST(Degenerate, SubjectShiftsOnlyGiveUndefinedF) {
  // Participants differ, levels do not, no interaction: SS_effect = SS_error = 0, SS_subjects > 0.
  const auto r = rm_anova(wide(3, {1, 1, 1, 4, 4, 4, 2, 2, 2}));
  EXPECT_FALSE(r.anova.F.has_value());
  EXPECT_FALSE(r.anova.partial_eta_squared.has_value());
  ASSERT_TRUE(r.anova.generalized_eta_squared.has_value());
  EXPECT_EQ(*r.anova.generalized_eta_squared, 0.0);
  EXPECT_GT(r.anova.ss_subjects, 0.0);
}

TEST(Degenerate, SingularCovarianceGivesWZero) {
  // n = 3 < k = 4: the 3 × 3 contrast covariance has rank ≤ 2, so W = 0 and χ² = ∞ where defined.
  const auto r = rm_anova(wide(4, {1, 4, 2, 8, 3, 3, 7, 5, 2, 6, 4, 9}));
  ASSERT_TRUE(r.mauchly.w.has_value());
  EXPECT_EQ(*r.mauchly.w, 0.0);
  // factor = n − 1 − (2·9 + 3 + 2)/18 = 2 − 1.28 > 0.
  ASSERT_TRUE(r.mauchly.chi_square.has_value());
  EXPECT_TRUE(std::isinf(*r.mauchly.chi_square));
  EXPECT_EQ(*r.mauchly.p, 0.0);
  ASSERT_TRUE(r.greenhouse_geisser.epsilon.has_value());
  EXPECT_GE(*r.greenhouse_geisser.epsilon, 1.0 / 3.0);
  EXPECT_LE(*r.greenhouse_geisser.epsilon, 1.0);
}

TEST(Degenerate, NoResultIsNaN) {
  // A sweep of awkward small data sets: nothing defined may be NaN.
  const std::vector<std::vector<double>> cases = {{1, 1, 1, 1, 1, 1}, {0, 1, 0, 1, 0, 1}, {1, 2, 3, 1, 2, 3},
                                                  {1, 2, 3, 2, 4, 6}, {0, 0, 0, 0, 0, 7}, {1e9, 1e9 + 1, 3, 4, 5, 6}};
  for (const auto& values : cases) {
    for (std::size_t k : {2u, 3u}) {
      const auto r = rm_anova(wide(k, values));
      const auto check = [&](const tava::stats::Value& v, const char* what) {
        if (v) {
          EXPECT_FALSE(std::isnan(*v)) << what << " for k=" << k << ", first value " << values[0];
        }
      };
      check(r.anova.F, "F");
      check(r.anova.p, "p");
      check(r.anova.partial_eta_squared, "pes");
      check(r.mauchly.w, "W");
      check(r.mauchly.chi_square, "chi2");
      check(r.mauchly.p, "mauchly p");
      check(r.greenhouse_geisser.epsilon, "gg");
      check(r.greenhouse_geisser.p, "gg p");
      check(r.huynh_feldt.epsilon_raw, "hf raw");
      check(r.huynh_feldt.p, "hf p");
      for (const auto& c : r.pairwise) {
        check(c.t, "t");
        check(c.p, "t p");
        check(c.cohens_dz, "dz");
        EXPECT_FALSE(std::isnan(c.sd_difference));
      }
    }
  }
}

// Properties on random data; the seed is printed on failure.
class Random : public ::testing::TestWithParam<unsigned> {};

TEST_P(Random, InvariancesAndBounds) {
  const unsigned seed = GetParam();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 gen(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  const std::size_t n = 4 + seed % 20, k = 2 + seed % 4;
  std::vector<double> v(n * k);
  for (std::size_t i = 0; i < n; ++i) {
    const double subject = 3.0 * z(gen);
    for (std::size_t j = 0; j < k; ++j)
      v[i * k + j] = subject + 0.4 * static_cast<double>(j) + (1.0 + static_cast<double>(j)) * z(gen);
  }
  const auto r = rm_anova(wide(k, v));
  // SS decomposition: SS_total = SS_effect + SS_subjects + SS_error.
  double grand = 0.0, ss_total = 0.0;
  for (double x : v) grand += x / static_cast<double>(v.size());
  for (double x : v) ss_total += (x - grand) * (x - grand);
  EXPECT_NEAR(r.anova.ss_effect + r.anova.ss_subjects + r.anova.ss_error, ss_total, 1e-9 * ss_total);
  // Epsilon bounds and ordering of the corrected p-values.
  const double p = static_cast<double>(k - 1);
  EXPECT_GE(*r.greenhouse_geisser.epsilon, 1.0 / p - 1e-12);
  EXPECT_LE(*r.greenhouse_geisser.epsilon, 1.0 + 1e-12);
  // Huynh-Feldt's estimate is never below Greenhouse-Geisser's: pε + (pε)² ≥ 2 because pε ≥ 1.
  if (r.huynh_feldt.epsilon_raw) {
    EXPECT_GE(*r.huynh_feldt.epsilon_raw, *r.greenhouse_geisser.epsilon - 1e-12);
  }
  for (const auto& q : {r.anova.p, r.greenhouse_geisser.p, r.huynh_feldt.p}) {
    if (q) {
      EXPECT_GE(*q, 0.0);
      EXPECT_LE(*q, 1.0);
    }
  }
  if (k > 2) {
    EXPECT_GE(*r.mauchly.w, 0.0);
    EXPECT_LE(*r.mauchly.w, 1.0);
  }
  // Adding a constant per participant changes only SS_subjects.
  auto shifted = v;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < k; ++j) shifted[i * k + j] += 10.0 * static_cast<double>(i);
  }
  const auto s = rm_anova(wide(k, shifted));
  EXPECT_NEAR(*s.anova.F, *r.anova.F, 1e-8 * *r.anova.F);
  EXPECT_NEAR(*s.greenhouse_geisser.epsilon, *r.greenhouse_geisser.epsilon, 1e-8);
  // Reversing the level order changes nothing but signs of the pairwise differences.
  auto reversed = wide(k, v);
  for (std::size_t i = 0; i < n; ++i)
    std::reverse(reversed.values.begin() + static_cast<long>(i * k),
                 reversed.values.begin() + static_cast<long>((i + 1) * k));
  const auto q = rm_anova(reversed);
  EXPECT_NEAR(*q.anova.F, *r.anova.F, 1e-9 * *r.anova.F);
  if (k > 2) {
    EXPECT_NEAR(*q.mauchly.w, *r.mauchly.w, 1e-9);
  }
  EXPECT_NEAR(*q.greenhouse_geisser.epsilon, *r.greenhouse_geisser.epsilon, 1e-9);
  // k = 2: F = t².
  if (k == 2) {
    EXPECT_NEAR(*r.anova.F, *r.pairwise[0].t * *r.pairwise[0].t, 1e-9 * *r.anova.F);
  }
  // Bonferroni: min(1, m·p).
  const double m = static_cast<double>(k * (k - 1) / 2);
  for (const auto& c : r.pairwise) EXPECT_NEAR(*c.p_bonferroni, std::min(1.0, m * *c.p), 1e-15);
}

INSTANTIATE_TEST_SUITE_P(Seeds, Random, ::testing::Range(1u, 41u));

// ---- Long data and its errors -------------------------------------------------------------------------

tava::stats::LongData parse(const std::string& text, bool drop = false) {
  return tava::stats::to_wide(tava::stats::parse_csv(text, "data.csv"), {"id", "cond", "y", {}, drop});
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const DataError& e) {
    return e.what();
  }
  return "no error";
}

TEST(LongData, ReshapesInOrderOfFirstAppearance) {
  const auto d = parse("id,cond,y\nb,Y,2\na,X,3\nb,X,1\na,Y,4\n").data;
  EXPECT_EQ(d.participants, (std::vector<std::string>{"b", "a"}));
  EXPECT_EQ(d.levels, (std::vector<std::string>{"Y", "X"}));
  EXPECT_EQ(d.values, (std::vector<double>{2, 1, 4, 3}));
}

TEST(LongData, RequestedLevelOrderComesFirst) {
  const auto t = tava::stats::parse_csv("id,cond,y\na,X,1\na,Y,2\na,Z,3\nb,X,1\nb,Y,2\nb,Z,3\n", "d.csv");
  const auto d = tava::stats::to_wide(t, {"id", "cond", "y", {"Z", "absent", "X"}, false}).data;
  EXPECT_EQ(d.levels, (std::vector<std::string>{"Z", "X", "Y"}));
  EXPECT_EQ(d.values, (std::vector<double>{3, 1, 2, 3, 1, 2}));
}

TEST(LongData, ErrorsNameRowOrParticipant) {
  EXPECT_EQ(error_of("id,cond,y\na,X,1\na,Y,2\nb,X,1\n"),
            "data.csv: participant 'b' (first seen in row 4) has no row for cond 'Y'; every participant needs one row "
            "for each of 'X', 'Y'");
  EXPECT_EQ(
      error_of("id,cond,y\na,X,1\na,Y,2\nb,X,1\nb,Y,3\na,X,5\n"),
      "data.csv row 6: duplicate row for participant 'a' at cond 'X' (first given in row 2); expected one row per "
      "participant and level");
  EXPECT_EQ(error_of("id,cond,y\na,X,1\na,Y,two\n"),
            "data.csv row 3, column 'y': 'two' is not a finite number (expected e.g. 0.75, '.' as decimal separator)");
  EXPECT_EQ(error_of("id,cond,y\na,X,1\na,Y,\n"),
            "data.csv row 3, column 'y': missing value for participant 'a' at cond 'Y'; expected a number");
  EXPECT_EQ(
      error_of("id,cond,y\na,X,1\na,Y,2\n"),
      "data.csv: 1 participant(s) with a value at every level of 'cond'; a repeated-measures ANOVA needs at least 2");
  EXPECT_EQ(error_of("id,cond,y\na,X,1\nb,X,2\n"),
            "data.csv: column 'cond' has 1 level ('X'); a repeated-measures ANOVA needs at least 2");
  EXPECT_EQ(error_of("id,condition,y\na,X,1\n"), "data.csv: no column 'cond' (columns: id, condition, y)");
  EXPECT_EQ(error_of("id,cond,y\n,X,1\n"), "data.csv row 2, column 'id': empty participant id");
  EXPECT_EQ(
      error_of("id,cond,y\na,X,1e999\n"),
      "data.csv row 2, column 'y': '1e999' is not a finite number (expected e.g. 0.75, '.' as decimal separator)");
  EXPECT_EQ(error_of("id,cond,y\na,X,\"1,5\"\n"),
            "data.csv row 2, column 'y': '1,5' is not a finite number (expected e.g. 0.75, '.' as decimal separator)");
}

TEST(LongData, DropIncompleteParticipants) {
  const auto d = parse("id,cond,y\na,X,1\na,Y,2\nb,X,NA\nb,Y,3\nc,X,1\nc,Y,5\nd,X,4\n", true);
  EXPECT_EQ(d.data.participants, (std::vector<std::string>{"a", "c"}));
  EXPECT_EQ(d.dropped, (std::vector<std::string>{"b", "d"}));
}

TEST(WideDataValidation, TooFewParticipantsOrLevels) {
  EXPECT_THROW(rm_anova(wide(2, {1, 2})), DataError);
  EXPECT_THROW(rm_anova(wide(1, {1, 2, 3})), DataError);
  auto d = wide(2, {1, 2, 3, 4});
  d.values[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(rm_anova(d), DataError);
}

// Found by fuzz_csv: values near 1e308 overflowed the sums of squares (F = inf/inf = NaN, and Boost threw a
// domain_error). Such values are rejected with a DataError naming the cell; 1e100 still works, and a value of
// 4.6e83 among small ones (found next: the GG epsilon was inf/inf) gives finite epsilons.
TEST(WideDataValidation, ValuesThatWouldOverflowAreRejectedByName) {
  try {
    rm_anova(wide(2, {1, 1e308, 8, 3}));
    FAIL() << "no DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("participant 'p1' at level 'L2'"), std::string::npos) << e.what();
  }
  const auto r = rm_anova(wide(2, {1, 1e100, 8, 3}));
  ASSERT_TRUE(r.anova.F.has_value());
  EXPECT_FALSE(std::isnan(*r.anova.F));
  const auto big = rm_anova(wide(3, {6, 6, 6, 4, 5, 4, 6, 5, 5, 5, 4.6e83, 5, 5, 4, 6}));
  ASSERT_TRUE(big.greenhouse_geisser.epsilon.has_value());
  EXPECT_GE(*big.greenhouse_geisser.epsilon, 0.5);
  EXPECT_LE(*big.greenhouse_geisser.epsilon, 1.0);
  ASSERT_TRUE(big.greenhouse_geisser.p.has_value());
  EXPECT_FALSE(std::isnan(*big.greenhouse_geisser.p));
}

}  // namespace

// The reported test (the paper's rule, shared by `tava report` and `tava power`): GG corrected df and p exactly
// when Mauchly's p < .05.
TEST(ReportedTest, GreenhouseGeisserExactlyWhenMauchlyRejectsAtFivePercent) {
  tava::stats::RmAnovaResult r;
  r.anova.df1 = 2, r.anova.df2 = 46, r.anova.p = 0.03;
  r.greenhouse_geisser.df1 = 1.5, r.greenhouse_geisser.df2 = 34.5, r.greenhouse_geisser.p = 0.06;
  r.mauchly.p = 0.049;
  auto t = tava::stats::reported_test(r);
  EXPECT_TRUE(t.greenhouse_geisser);
  EXPECT_EQ(t.df1, 1.5);
  EXPECT_EQ(t.df2, 34.5);
  EXPECT_EQ(t.p, 0.06);
  r.mauchly.p = tava::stats::kSphericityAlpha;  // not below .05: sphericity is not rejected
  t = tava::stats::reported_test(r);
  EXPECT_FALSE(t.greenhouse_geisser);
  EXPECT_EQ(t.df1, 2.0);
  EXPECT_EQ(t.df2, 46.0);
  EXPECT_EQ(t.p, 0.03);
  r.mauchly.p.reset();  // k = 2: no Mauchly test
  EXPECT_FALSE(tava::stats::reported_test(r).greenhouse_geisser);
  EXPECT_EQ(tava::stats::kSphericityAlpha, 0.05);
}

TEST(ReportedTest, UclaExampleKeepsSphericity) {
  // Mauchly p = .276: the uncorrected F(2, 8), p = .044 is reported.
  const auto r = rm_anova(wide(3, {100, 90, 130, 90, 100, 100, 110, 110, 109, 100, 90, 109, 100, 100, 130}));
  const auto t = tava::stats::reported_test(r);
  EXPECT_FALSE(t.greenhouse_geisser);
  EXPECT_EQ(t.df1, 2.0);
  EXPECT_EQ(t.df2, 8.0);
  EXPECT_DOUBLE_EQ(round_to(*t.p, 3), 0.044);
}

// Effect sizes' intervals (effect_sizes.hpp, stats::effect_intervals): known answers from R's effectsize 0.8.3
// (fixtures/<name>.effects.json, make_effect_fixtures.R) and properties that hold whatever the data.
#include "tava/stats/effect_sizes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "tava/stats/csv.hpp"
#include "tava/stats/distributions.hpp"
#include "tava/stats/rm_anova.hpp"

namespace {

using tava::stats::Alternative;
using tava::stats::Interval;
using tava::stats::partial_eta_squared_ci;

std::string fixture_dir() {
  const char* dir = std::getenv("TAVA_STATS_FIXTURES");
  return dir ? dir : "tests/stats/fixtures";
}

// effectsize's own bounds come from optim, good to ~5e-7 (an η² in [0, 1], a d_z of order 1): compared to 1e-6
// absolute. The `exact` bounds (roots of the script's Poisson-mixture F cdf and integrated t cdf) to 1e-9
// relative.
void expect_effectsize(double actual, const nlohmann::json& expected, const std::string& what) {
  EXPECT_LE(std::fabs(actual - expected.get<double>()), 1e-6)
      << what << ": got " << actual << ", effectsize gives " << expected;
}
void expect_exact(double actual, const nlohmann::json& expected, const std::string& what) {
  const double e = expected.get<double>();
  EXPECT_LE(std::fabs(actual - e), 1e-9 * std::fabs(e) + 1e-12) << what << ": got " << actual << ", R's root " << e;
}

class EffectFixture : public ::testing::TestWithParam<const char*> {};

TEST_P(EffectFixture, MatchesEffectsize) {
  const std::string name = GetParam();
  std::ifstream in(fixture_dir() + "/" + name + ".effects.json");
  ASSERT_TRUE(in) << "missing fixture " << name << ".effects.json in " << fixture_dir();
  const auto expected = nlohmann::json::parse(in);
  const auto table = tava::stats::read_csv(fixture_dir() + "/" + name + ".csv");
  const auto r = tava::stats::rm_anova(tava::stats::to_wide(table, {"subject", "condition", "y", {}, false}).data);
  ASSERT_TRUE(r.anova.F.has_value());

  for (const auto& e : expected["partial_eta_squared"]) {
    const bool gg = e["test"] == "greenhouse_geisser";
    const double df1 = gg ? *r.greenhouse_geisser.df1 : r.anova.df1;
    const double df2 = gg ? *r.greenhouse_geisser.df2 : r.anova.df2;
    const auto alternative = e["alternative"] == "two.sided" ? Alternative::two_sided : Alternative::greater;
    const std::string what = name + " " + e["test"].get<std::string>() + " " + e["alternative"].get<std::string>() +
                             " " + std::to_string(e["level"].get<double>());
    EXPECT_NEAR(df1, e["df1"].get<double>(), 1e-9 * df1) << what;
    EXPECT_NEAR(df2, e["df2"].get<double>(), 1e-9 * df2) << what;
    EXPECT_NEAR(*r.anova.partial_eta_squared, e["estimate"].get<double>(), 1e-9) << what;
    const Interval ci = partial_eta_squared_ci(*r.anova.F, df1, df2, e["level"].get<double>(), alternative);
    expect_effectsize(ci.lower, e["lower"], what + " lower");
    expect_effectsize(ci.upper, e["upper"], what + " upper");
    expect_exact(ci.lower, e["exact"]["lower"], what + " lower");
    expect_exact(ci.upper, e["exact"]["upper"], what + " upper");
  }

  // effect_intervals: the report's η² interval (90% two-sided on the reported test) and the pairs' (95%).
  const auto test = tava::stats::reported_test(r);
  const auto intervals = tava::stats::effect_intervals(r, test);
  ASSERT_TRUE(intervals.partial_eta_squared.has_value());
  const auto reported = std::find_if(expected["partial_eta_squared"].begin(), expected["partial_eta_squared"].end(),
                                     [&](const nlohmann::json& e) {
                                       return e["test"] == (test.greenhouse_geisser ? "greenhouse_geisser" : "none") &&
                                              e["alternative"] == "two.sided" && e["level"].get<double>() == 0.9;
                                     });
  ASSERT_NE(reported, expected["partial_eta_squared"].end());
  expect_exact(intervals.partial_eta_squared->lower, (*reported)["exact"]["lower"], name + " reported lower");
  expect_exact(intervals.partial_eta_squared->upper, (*reported)["exact"]["upper"], name + " reported upper");

  ASSERT_EQ(intervals.pairwise.size(), r.pairwise.size());
  ASSERT_EQ(expected["pairwise"].size(), r.pairwise.size());
  for (const auto& e : expected["pairwise"]) {
    const std::string ea = e["a"], eb = e["b"];
    const auto it = std::find_if(r.pairwise.begin(), r.pairwise.end(),
                                 [&](const auto& x) { return (x.a == ea && x.b == eb) || (x.a == eb && x.b == ea); });
    ASSERT_NE(it, r.pairwise.end()) << ea << " vs " << eb;
    const auto& pi = intervals.pairwise[static_cast<std::size_t>(it - r.pairwise.begin())];
    const bool flip = it->a != ea;  // our pair may be in the other order: the interval of −d
    const auto lower = [&](const Interval& i) { return flip ? -i.upper : i.lower; };
    const auto upper = [&](const Interval& i) { return flip ? -i.lower : i.upper; };
    const std::string what = name + " " + ea + " - " + eb;
    expect_exact(lower(pi.mean_difference), e["mean_difference"]["lower"], what + " mean difference lower");
    expect_exact(upper(pi.mean_difference), e["mean_difference"]["upper"], what + " mean difference upper");
    ASSERT_TRUE(pi.cohens_dz.has_value()) << what;
    if (e["cohens_dz"]["effectsize_accurate"].get<bool>()) {  // false: R's pt is inaccurate at |ncp| > 37.62
      expect_effectsize(lower(*pi.cohens_dz), e["cohens_dz"]["lower"], what + " dz lower");
      expect_effectsize(upper(*pi.cohens_dz), e["cohens_dz"]["upper"], what + " dz upper");
    }
    expect_exact(lower(*pi.cohens_dz), e["cohens_dz"]["exact"]["lower"], what + " dz lower");
    expect_exact(upper(*pi.cohens_dz), e["cohens_dz"]["exact"]["upper"], what + " dz upper");
  }
}

INSTANTIATE_TEST_SUITE_P(R, EffectFixture,
                         ::testing::Values("spherical_k3_n24", "spherical_k4_n20", "nonspherical_k3_n24",
                                           "nonspherical_k4_n12", "nonspherical_k5_n16_shuffled", "k2_n10", "k2_n3",
                                           "small_n3_k3", "small_n4_k4", "ties_likert_k3_n15", "null_k3_n30",
                                           "large_effect_k3_n8", "ucla_spss_k3_n5"));

double eta(double f, double df1, double df2) {
  return f * df1 / (f * df1 + df2);
}

// Properties over a grid of F and df: the interval holds the estimate, a higher level gives a wider interval,
// the one-sided bound is the two-sided one at 2c − 1, and the lower bound is 0 exactly when p ≥ α/2.
TEST(EtaSquaredInterval, Properties) {
  for (double df1 : {1.0, 1.37, 2.0, 4.0}) {
    for (double df2 : {2.0, 8.0, 23.5, 60.0}) {
      for (double f : {0.0, 0.3, 1.0, 2.5, 4.0, 9.0, 40.0}) {
        const std::string what = "F(" + std::to_string(df1) + ", " + std::to_string(df2) + ") = " + std::to_string(f);
        const Interval c90 = partial_eta_squared_ci(f, df1, df2, 0.90);
        const Interval c95 = partial_eta_squared_ci(f, df1, df2, 0.95);
        const Interval c99 = partial_eta_squared_ci(f, df1, df2, 0.99);
        const double e = eta(f, df1, df2);
        for (const Interval& c : {c90, c95, c99}) {
          EXPECT_GE(c.lower, 0.0) << what;
          EXPECT_LE(c.upper, 1.0) << what;
          EXPECT_LE(c.lower, e + 1e-12) << what;
          if (f > 0.0) {
            EXPECT_GE(c.upper, e) << what;
          }
        }
        EXPECT_LE(c95.lower, c90.lower) << what;
        EXPECT_GE(c95.upper, c90.upper) << what;
        EXPECT_LE(c99.lower, c95.lower) << what;
        EXPECT_GE(c99.upper, c95.upper) << what;
        if (c90.lower > 0.0) {
          EXPECT_LT(c95.lower, c90.lower) << what;  // strictly wider where the bound is not clipped at 0
        }
        const Interval greater = partial_eta_squared_ci(f, df1, df2, 0.95, Alternative::greater);
        EXPECT_EQ(greater.lower, c90.lower) << what;
        EXPECT_EQ(greater.upper, 1.0) << what;
        // The lower bound is 0 exactly when the central F's p = P(F > f) ≥ .05 (the 90% interval's α/2).
        const double p = tava::stats::f_upper_tail(f, df1, df2);
        if (p >= 0.05 + 1e-9) {
          EXPECT_EQ(c90.lower, 0.0) << what << ", p " << p;
        } else if (p < 0.05 - 1e-9) {
          EXPECT_GT(c90.lower, 0.0) << what << ", p " << p;
        }
      }
    }
  }
}

TEST(EtaSquaredInterval, ZeroEffectAndInfiniteF) {
  const Interval zero = partial_eta_squared_ci(0.0, 2.0, 46.0, 0.90);
  EXPECT_EQ(zero.lower, 0.0);
  EXPECT_EQ(zero.upper, 0.0);  // F = 0 lies below every noncentral F's 5% quantile
  const Interval inf = partial_eta_squared_ci(std::numeric_limits<double>::infinity(), 2.0, 46.0, 0.90);
  EXPECT_EQ(inf.lower, 1.0);
  EXPECT_EQ(inf.upper, 1.0);
}

TEST(EtaSquaredInterval, RefusesBadArguments) {
  const auto message = [](auto&& call) {
    try {
      call();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { partial_eta_squared_ci(2.0, 2.0, 10.0, 1.0); }).find("confidence level 1"), std::string::npos);
  EXPECT_NE(message([] { partial_eta_squared_ci(2.0, 0.0, 10.0, 0.9); }).find("df1 0"), std::string::npos);
  EXPECT_NE(message([] { partial_eta_squared_ci(-1.0, 2.0, 10.0, 0.9); }).find("F -1"), std::string::npos);
  EXPECT_NE(message([] { tava::stats::t_noncentrality_ci(std::nan(""), 3.0, 0.95); }).find("must be finite"),
            std::string::npos);
}

// d_z's interval: holds d_z, widens with the level, is antisymmetric in t; t = 0 gives a symmetric interval.
TEST(DzInterval, Properties) {
  for (double df : {2.0, 9.0, 29.0}) {
    for (double t : {-6.0, -1.5, 0.0, 0.4, 2.2, 8.0}) {
      const double n = df + 1.0, dz = t / std::sqrt(n);
      const Interval c95 = tava::stats::t_noncentrality_ci(t, df, 0.95);
      const Interval c99 = tava::stats::t_noncentrality_ci(t, df, 0.99);
      const Interval neg = tava::stats::t_noncentrality_ci(-t, df, 0.95);
      EXPECT_LT(c95.lower / std::sqrt(n), dz);
      EXPECT_GT(c95.upper / std::sqrt(n), dz);
      EXPECT_LT(c99.lower, c95.lower);
      EXPECT_GT(c99.upper, c95.upper);
      EXPECT_NEAR(neg.lower, -c95.upper, 1e-9 * (1 + std::fabs(c95.upper)));
      EXPECT_NEAR(neg.upper, -c95.lower, 1e-9 * (1 + std::fabs(c95.lower)));
    }
  }
}

// Degenerate pairs: a constant difference has a zero-width mean-difference interval and no d_z interval; an
// infinite F gives ηp² = 1 with [1, 1]; an undefined F gives no interval.
TEST(EffectIntervals, DegenerateData) {
  tava::stats::WideData constant{{"a", "b", "c"}, {"X", "Y"}, {1, 3, 2, 4, 5, 7}};
  auto r = tava::stats::rm_anova(constant);
  auto iv = tava::stats::effect_intervals(r, tava::stats::reported_test(r));
  ASSERT_EQ(iv.pairwise.size(), 1u);
  EXPECT_EQ(iv.pairwise[0].mean_difference.lower, -2.0);
  EXPECT_EQ(iv.pairwise[0].mean_difference.upper, -2.0);
  EXPECT_FALSE(iv.pairwise[0].cohens_dz.has_value());
  ASSERT_TRUE(iv.partial_eta_squared.has_value());
  EXPECT_EQ(iv.partial_eta_squared->lower, 1.0);
  EXPECT_EQ(iv.partial_eta_squared->upper, 1.0);

  tava::stats::WideData flat{{"a", "b"}, {"X", "Y"}, {1, 1, 2, 2}};
  r = tava::stats::rm_anova(flat);
  iv = tava::stats::effect_intervals(r, tava::stats::reported_test(r));
  EXPECT_FALSE(iv.partial_eta_squared.has_value());
  EXPECT_EQ(iv.pairwise[0].mean_difference.lower, 0.0);
  EXPECT_FALSE(iv.pairwise[0].cohens_dz.has_value());
}

}  // namespace

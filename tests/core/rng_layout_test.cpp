// Random numbers (tava::Rng) and the mission-layout generator (model.md §1).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>

#include "reference.hpp"
#include "tava/core/layout.hpp"
#include "tava/core/rng.hpp"

namespace tava {
namespace {

TEST(Rng, DeterministicForASeed) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t x = a.next();
    EXPECT_EQ(x, b.next());
    differs = differs || x != c.next();
  }
  EXPECT_TRUE(differs);
  Rng d(7), e(7);
  for (int i = 0; i < 200; ++i) {
    EXPECT_EQ(d.normal(), e.normal());
    EXPECT_EQ(d.beta(4, 28), e.beta(4, 28));
    EXPECT_EQ(d.gamma(0.3), e.gamma(0.3));
  }
}

TEST(Rng, DeriveGivesDistinctReproducibleStreams) {
  std::set<std::uint64_t> firsts;
  for (std::uint64_t p = 0; p < 50; ++p) {
    for (std::uint64_t m = 0; m < 4; ++m) {
      Rng r = Rng::derive(1, {p, m});
      firsts.insert(r.next());
    }
  }
  EXPECT_EQ(firsts.size(), 200u);
  EXPECT_NE(Rng::derive(1, {0}).next(), Rng::derive(2, {0}).next());
  EXPECT_NE(Rng::derive(1, {0, 1}).next(), Rng::derive(1, {1, 0}).next());
  EXPECT_NE(Rng::derive(1, {0}).next(), Rng::derive(1, {0, 0}).next());
  EXPECT_NE(Rng::derive(5, {}).next(), Rng(5).next());
  Rng x = Rng::derive(9, {3, 4}), y = Rng::derive(9, {3, 4});
  for (int i = 0; i < 100; ++i) EXPECT_EQ(x.next(), y.next());
  // Two derived streams are uncorrelated: the correlation of 20000 uniforms is within noise.
  Rng u = Rng::derive(1, {0}), v = Rng::derive(1, {1});
  const int n = 20000;
  double suv = 0, su = 0, sv = 0;
  for (int i = 0; i < n; ++i) {
    const double a = u.uniform(), b = v.uniform();
    suv += a * b, su += a, sv += b;
  }
  const double cov = suv / n - (su / n) * (sv / n);
  EXPECT_LT(std::abs(cov / (1.0 / 12.0)), 4.0 / std::sqrt(n));
}

TEST(Rng, UniformBelowAndBernoulli) {
  Rng r(1);
  const int n = 40000;
  int counts[7] = {0, 0, 0, 0, 0, 0, 0};
  double s = 0;
  int heads = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double o = r.uniform_open();
    ASSERT_GT(o, 0.0);
    ASSERT_LT(o, 1.0);
    s += u;
    const auto k = r.below(7);
    ASSERT_LT(k, 7u);
    ++counts[k];
    heads += r.bernoulli(0.3);
  }
  EXPECT_NEAR(s / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
  for (int c : counts) EXPECT_NEAR(c, n / 7.0, 4 * std::sqrt(n * (1 / 7.0) * (6 / 7.0)));
  EXPECT_NEAR(heads, 0.3 * n, 4 * std::sqrt(n * 0.21));
  EXPECT_EQ(r.below(1), 0u);
  EXPECT_FALSE(r.bernoulli(0.0));
  EXPECT_TRUE(r.bernoulli(1.0));
}

// Sample mean (and variance) within 4 standard errors.
void check_moments(const char* what, const std::function<double()>& draw, double mean, double variance) {
  const int n = 40000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = draw();
    ASSERT_TRUE(std::isfinite(x)) << what;
    s += x, s2 += x * x;
  }
  const double m = s / n, v = s2 / n - m * m;
  EXPECT_NEAR(m, mean, 4 * std::sqrt(variance / n)) << what;
  EXPECT_NEAR(v, variance, 0.05 * variance) << what;
}

TEST(Rng, SampleMoments) {
  Rng r(2718);
  check_moments(
      "normal", [&] { return r.normal(); }, 0.0, 1.0);
  // Gamma(k, 1): mean k, variance k (k < 1 uses the boosted branch)
  check_moments(
      "gamma(0.5)", [&] { return r.gamma(0.5); }, 0.5, 0.5);
  check_moments(
      "gamma(3.5)", [&] { return r.gamma(3.5); }, 3.5, 3.5);
  check_moments(
      "gamma(1)", [&] { return r.gamma(1.0); }, 1.0, 1.0);
  // Beta(a, b): mean a/(a+b), variance ab / ((a+b)²(a+b+1))
  check_moments(
      "beta(2, 5)", [&] { return r.beta(2, 5); }, 2.0 / 7, 10.0 / (49 * 8));
  check_moments(
      "beta(4, 28)", [&] { return r.beta(4, 28); }, 4.0 / 32, 112.0 / (32 * 32 * 33));
  check_moments(
      "beta(0.5, 0.5)", [&] { return r.beta(0.5, 0.5); }, 0.5, 0.25 / 2);
  check_moments(
      "beta(60, 30)", [&] { return r.beta(60, 30); }, 60.0 / 90, 1800.0 / (8100 * 91));
}

TEST(Layout, DefaultMission) {
  const MissionLayout l = generate_layout(1);
  EXPECT_EQ(l.sites(), 40);
  EXPECT_EQ(l.seed, 1u);
  int threats = 0;
  for (int D : l.threat) {
    EXPECT_TRUE(D == 0 || D == 1);
    threats += D;
  }
  EXPECT_EQ(threats, 23);  // round(0.575·40)
  ASSERT_EQ(l.prior_threat.size(), 40u);
  for (double d : l.prior_threat) EXPECT_EQ(d, 0.575);
  ASSERT_EQ(l.after_scan.size(), 40u);
}

TEST(Layout, ExactThreatCount) {
  for (int n : {1, 2, 3, 7, 10, 19, 21, 39, 40, 41, 99, 101, 333}) {
    LayoutOptions o;
    o.sites = n;
    const MissionLayout l = generate_layout(static_cast<std::uint64_t>(n), o);
    int threats = 0;
    for (int D : l.threat) threats += D;
    // round(0.575·N) with halves rounded up: 23N/40 rounded = floor((23N + 20) / 40)
    EXPECT_EQ(threats, (23 * n + 20) / 40) << "N = " << n;
  }
  LayoutOptions o;
  o.sites = 10;
  o.threat_fraction = 0.0;
  for (int D : generate_layout(3, o).threat) EXPECT_EQ(D, 0);
  o.threat_fraction = 1.0;
  for (int D : generate_layout(3, o).threat) EXPECT_EQ(D, 1);
}

// model.md §1 asks for exactly round(0.575·N) threat sites. When 0.575·N is exactly a half
// (N = 20, 100, 180, 340, …), binary rounding makes 0.575 * 100 = 57.49999999999999; the generator must
// still round the half up (N = 100 → 58, N = 180 → 104, N = 340 → 196).
TEST(Layout, ThreatCountRoundsHalvesUpDespiteBinaryRounding) {
  for (int n : {20, 100, 180, 340}) {
    LayoutOptions o;
    o.sites = n;
    const MissionLayout l = generate_layout(1, o);
    int threats = 0;
    for (int D : l.threat) threats += D;
    // 23N/40 = k + ½ exactly; k + 1 is the rounding under both half-up and half-even for these N.
    EXPECT_EQ(threats, (23 * n + 20) / 40)
        << "N = " << n << ": round(0.575 * " << n << ") = round(" << (23 * n) / 40 << ".5)";
  }
}

TEST(Layout, PureFunctionOfTheSeed) {
  const MissionLayout a = generate_layout(17), b = generate_layout(17), c = generate_layout(18);
  EXPECT_EQ(a.threat, b.threat);
  EXPECT_EQ(a.after_scan, b.after_scan);
  EXPECT_EQ(a.prior_threat, b.prior_threat);
  EXPECT_TRUE(a.threat != c.threat || a.after_scan != c.after_scan);
  // Threat positions vary with the seed: over 200 seeds every site is sometimes a threat and sometimes not.
  std::vector<int> hits(40, 0);
  for (std::uint64_t s = 0; s < 200; ++s) {
    const auto l = generate_layout(s);
    for (int i = 0; i < 40; ++i) hits[i] += l.threat[i];
  }
  for (int h : hits) {
    EXPECT_GT(h, 0);
    EXPECT_LT(h, 200);
  }
}

TEST(Layout, AfterScanLevels) {
  // s ~ Beta(4, 28) without a threat (mean 0.125), 1 − Beta(4, 28) with one.
  int without = 0, without_low = 0, with = 0, with_high = 0;
  double sum_without = 0;
  for (std::uint64_t s = 0; s < 100; ++s) {
    const auto l = generate_layout(s);
    for (int i = 0; i < l.sites(); ++i) {
      const double x = l.after_scan[i];
      ASSERT_GT(x, 0.0);
      ASSERT_LT(x, 1.0);
      if (l.threat[i]) {
        ++with;
        with_high += x > 0.5;
      } else {
        ++without;
        without_low += x < 0.5;
        sum_without += x;
      }
    }
  }
  EXPECT_GE(without_low, static_cast<int>(0.99 * without));
  EXPECT_GE(with_high, static_cast<int>(0.99 * with));
  const double se = std::sqrt(112.0 / (32 * 32 * 33) / without);
  EXPECT_NEAR(sum_without / without, 0.125, 4 * se);
}

TEST(Layout, Validation) {
  LayoutOptions o;
  o.sites = 0;
  EXPECT_INVALID_INPUT(generate_layout(1, o), "sites", "0");
  o = {};
  o.threat_fraction = 1.5;
  EXPECT_INVALID_INPUT(generate_layout(1, o), "threat fraction", "1.5", "[0, 1]");
  o = {};
  o.prior_threat = -0.1;
  EXPECT_INVALID_INPUT(generate_layout(1, o), "prior threat", "-0.1");
  o = {};
  o.scan_a = 0.0;
  EXPECT_INVALID_INPUT(generate_layout(1, o), "scan");
}

}  // namespace
}  // namespace tava

// Estimating θ = (α0, β0, v_s, v_f) from trust reports (model.md §3): the likelihood by hand, its gradient,
// and that TrustEstimator::fit reaches the bounded maximum.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <memory>

#include "reference.hpp"
#include "tava/core/trust.hpp"
#include "tava/sim/participant.hpp"

namespace tava {
namespace {

using Vec4 = std::array<double, 4>;
TrustParams to_theta(const Vec4& x) {
  return {x[0], x[1], x[2], x[3]};
}
Vec4 to_vec(const TrustParams& t) {
  return {t.alpha0, t.beta0, t.v_s, t.v_f};
}

struct Report {
  int successes, failures;
  double report;
};

// ℓ(θ) = Σ_j log BetaPDF(clip(t_j); α_j, β_j), written with std::lgamma (independent of the library).
double ref_log_likelihood(const std::vector<Report>& reports, const TrustParams& th) {
  double ll = 0.0;
  for (const Report& r : reports) {
    const double t = std::clamp(r.report, 0.01, 0.99);
    const double a = th.alpha0 + th.v_s * r.successes, b = th.beta0 + th.v_f * r.failures;
    ll += std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + (a - 1) * std::log(t) + (b - 1) * std::log(1 - t);
  }
  return ll;
}

TrustEstimator make_estimator(const std::vector<Report>& reports, TrustFitOptions options = {}) {
  TrustEstimator e(options);
  for (const Report& r : reports) e.add_report(r.successes, r.failures, r.report);
  return e;
}

// The projected gradient (components pushing out of the box removed) computed here from the gradient.
double my_projected_gradient_norm(const TrustEstimator& e, const TrustParams& th) {
  Vec4 g{};
  (void)e.objective(th, g);
  const Vec4 x = to_vec(th), lo = e.options().bounds.lower(), hi = e.options().bounds.upper();
  double sq = 0.0;
  for (int k = 0; k < 4; ++k) {
    if (x[k] <= lo[k] + 1e-12 && g[k] < 0) continue;
    if (x[k] >= hi[k] - 1e-12 && g[k] > 0) continue;
    sq += g[k] * g[k];
  }
  return std::sqrt(sq);
}

// Projected-gradient ascent with backtracking on a diagonally rescaled gradient (step_k ∝ x_k²), from `x`.
double ascend(const TrustEstimator& e, Vec4 x, int iterations) {
  const Vec4 lo = e.options().bounds.lower(), hi = e.options().bounds.upper();
  for (int k = 0; k < 4; ++k) x[k] = std::clamp(x[k], lo[k], hi[k]);
  Vec4 g{};
  double f = e.objective(to_theta(x), g);
  double step = 1e-3;
  for (int it = 0; it < iterations; ++it) {
    bool moved = false;
    for (int tries = 0; tries < 60 && !moved; ++tries) {
      Vec4 y{};
      double predicted = 0.0;
      for (int k = 0; k < 4; ++k) {
        y[k] = std::clamp(x[k] + step * x[k] * x[k] * g[k], lo[k], hi[k]);
        predicted += g[k] * (y[k] - x[k]);
      }
      Vec4 gy{};
      const double fy = e.objective(to_theta(y), gy);
      if (fy >= f + 1e-4 * predicted && fy > f) {
        x = y, g = gy, f = fy, moved = true;
        step *= 2.0;
      } else {
        step *= 0.5;
      }
    }
    if (!moved) break;
  }
  return f;
}

// The best objective found by a dense multi-start search: a coarse grid (evaluated) whose best points are
// refined, plus random starts, all refined by ascend().
double dense_search(const TrustEstimator& e, Rng& rng) {
  const std::array<double, 3> shapes{1.0, 30.0, 200.0}, rates{0.1, 20.0, 200.0};
  std::vector<std::pair<double, Vec4>> grid;
  for (double a : shapes)
    for (double b : shapes)
      for (double s : rates)
        for (double f : rates) grid.push_back({e.objective({a, b, s, f}), Vec4{a, b, s, f}});
  std::sort(grid.begin(), grid.end(), [](const auto& l, const auto& r) { return l.first > r.first; });
  double best = grid.front().first;
  for (int i = 0; i < 4; ++i) best = std::max(best, ascend(e, grid[i].second, 4000));
  for (int i = 0; i < 12; ++i) {
    const Vec4 x{1 + 199 * rng.uniform(), 1 + 199 * rng.uniform(), 0.1 + 100 * rng.uniform(),
                 0.1 + 100 * rng.uniform()};
    best = std::max(best, ascend(e, x, 4000));
  }
  return best;
}

// A simulated mission's reports from known θ: success w.p. 0.6, t_j ~ Beta(α_j, β_j), slider-rounded.
std::vector<Report> simulate_reports(const TrustParams& theta, int sites, Rng& rng) {
  sim::Participant p;
  p.theta = theta;
  std::vector<Report> out;
  int s = 0, f = 0;
  out.push_back({0, 0, sim::slider_report(p, sim::draw_trust(p, 0, 0, rng))});
  for (int j = 0; j < sites; ++j) {
    (rng.bernoulli(0.6) ? s : f) += 1;
    out.push_back({s, f, sim::slider_report(p, sim::draw_trust(p, s, f, rng))});
  }
  return out;
}

TrustParams random_theta(Rng& rng) {
  return {5 + 75 * rng.uniform(), 5 + 75 * rng.uniform(), 1 + 39 * rng.uniform(), 1 + 39 * rng.uniform()};
}

TEST(TrustFit, LogLikelihoodByHand) {
  // One report t0 = 0.5 with θ = (2, 2, ·, ·): BetaPDF(0.5; 2, 2) = 6·0.5·0.5 = 1.5
  TrustEstimator e;
  e.add_report(0, 0, 0.5);
  EXPECT_NEAR(e.log_likelihood({2, 2, 1, 1}), std::log(1.5), 1e-12);
  // After one success, report 0.25 with v_s = 1: Beta(3, 2), pdf = 12·x²·(1 − x) = 12·0.0625·0.75 = 0.5625
  e.add_report(1, 0, 0.25);
  EXPECT_NEAR(e.log_likelihood({2, 2, 1, 1}), std::log(1.5) + std::log(0.5625), 1e-12);
  // After a failure with v_f = 2: Beta(3, 4) at 0.5: pdf = 60·x²·(1 − x)³ = 60/32 = 1.875
  e.add_report(1, 1, 0.5);
  EXPECT_NEAR(e.log_likelihood({2, 2, 1, 2}), std::log(1.5) + std::log(0.5625) + std::log(1.875), 1e-12);
  EXPECT_EQ(e.num_reports(), 3u);
}

TEST(TrustFit, ReportsAreClipped) {
  TrustEstimator e;
  EXPECT_DOUBLE_EQ(e.clip(1.0), 0.99);
  EXPECT_DOUBLE_EQ(e.clip(0.0), 0.01);
  EXPECT_DOUBLE_EQ(e.clip(0.5), 0.5);
  TrustEstimator a, b;
  a.add_report(0, 0, 1.0);
  a.add_report(1, 0, 0.0);
  b.add_report(0, 0, 0.99);
  b.add_report(1, 0, 0.01);
  EXPECT_DOUBLE_EQ(a.log_likelihood({5, 3, 2, 2}), b.log_likelihood({5, 3, 2, 2}));
  EXPECT_TRUE(std::isfinite(a.log_likelihood({5, 3, 2, 2})));
}

TEST(TrustFit, LogLikelihoodMatchesReference) {
  Rng rng(7);
  for (int seed = 0; seed < 5; ++seed) {
    const auto reports = simulate_reports(random_theta(rng), 12, rng);
    const TrustEstimator e = make_estimator(reports);
    for (int i = 0; i < 20; ++i) {
      const TrustParams th = random_theta(rng);
      EXPECT_NEAR(e.log_likelihood(th), ref_log_likelihood(reports, th), 1e-9 * (1 + std::abs(e.log_likelihood(th))));
    }
  }
}

TEST(TrustFit, InitialGuess) {
  TrustEstimator e;
  // α0 = 100·t0, β0 = 100·(1 − t0), v_s = 20, v_f = 30
  TrustParams g = e.initial_guess(0.7);
  EXPECT_NEAR(g.alpha0, 70.0, 1e-12);
  EXPECT_NEAR(g.beta0, 30.0, 1e-12);
  EXPECT_EQ(g.v_s, 20.0);
  EXPECT_EQ(g.v_f, 30.0);
  // t0 = 1 is clipped to 0.99 first: α0 = 99, β0 = 1 (the lower bound)
  g = e.initial_guess(1.0);
  EXPECT_NEAR(g.alpha0, 99.0, 1e-12);
  EXPECT_NEAR(g.beta0, 1.0, 1e-12);
  g = e.initial_guess(0.0);
  EXPECT_NEAR(g.alpha0, 1.0, 1e-12);
  EXPECT_NEAR(g.beta0, 99.0, 1e-12);
}

TEST(TrustFit, GradientMatchesFiniteDifferences) {
  Rng rng(99);
  TrustFitOptions map;
  map.estimation = TrustEstimation::maximum_a_posteriori;
  map.prior.shape = {3, 2, 4, 1.5};
  map.prior.rate = {0.05, 0.1, 0.2, 0.04};
  for (int trial = 0; trial < 10; ++trial) {
    const auto reports = simulate_reports(random_theta(rng), 10, rng);
    for (const TrustFitOptions& options : {TrustFitOptions{}, map}) {
      const TrustEstimator e = make_estimator(reports, options);
      const Vec4 x = to_vec(random_theta(rng));
      Vec4 g{};
      (void)e.objective(to_theta(x), g);
      Vec4 gl{};
      (void)e.log_likelihood(to_theta(x), gl);
      for (int k = 0; k < 4; ++k) {
        const double h = 1e-5 * x[k];
        Vec4 up = x, down = x;
        up[k] += h;
        down[k] -= h;
        const double fd = (e.objective(to_theta(up)) - e.objective(to_theta(down))) / (2 * h);
        EXPECT_NEAR(g[k], fd, 1e-5 * (1 + std::abs(fd))) << "component " << k << " trial " << trial;
        const double fdl =
            (ref_log_likelihood(reports, to_theta(up)) - ref_log_likelihood(reports, to_theta(down))) / (2 * h);
        EXPECT_NEAR(gl[k], fdl, 1e-5 * (1 + std::abs(fdl))) << "likelihood component " << k << " trial " << trial;
      }
    }
  }
}

TEST(TrustFit, ReachesTheMaximumOfADenseSearch) {
  // Small data sets: a hand-written one and simulated ones (2 to 7 reports).
  std::vector<std::vector<Report>> datasets{
      {{0, 0, 0.62}, {1, 0, 0.70}, {2, 0, 0.74}, {2, 1, 0.55}, {3, 1, 0.66}},
      {{0, 0, 0.5}},
      {{0, 0, 0.9}, {0, 1, 0.4}, {0, 2, 0.2}},
      {{0, 0, 0.3}, {1, 0, 0.5}, {2, 0, 0.7}, {3, 0, 0.86}},  // all successes: v_f is undetermined
  };
  Rng rng(314);
  for (int i = 0; i < 4; ++i) datasets.push_back(simulate_reports(random_theta(rng), 1 + 2 * i, rng));
  for (std::size_t d = 0; d < datasets.size(); ++d) {
    TrustEstimator e = make_estimator(datasets[d]);
    const TrustFit fit = e.fit(e.initial_guess(datasets[d][0].report));
    const double best = dense_search(e, rng);
    EXPECT_GE(fit.log_likelihood, best - 1e-9) << "data set " << d;
    EXPECT_TRUE(fit.converged) << "data set " << d;
    EXPECT_LT(my_projected_gradient_norm(e, fit.theta), 1e-6) << "data set " << d;
    // Sanity of the reference search itself: it gets close to the fit, so the comparison is not vacuous.
    EXPECT_NEAR(best, fit.log_likelihood, 1e-3) << "data set " << d;
  }
}

TEST(TrustFit, NeverBelowTheGeneratingParameters) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    Rng rng(seed);
    const TrustParams truth = random_theta(rng);
    const auto reports = simulate_reports(truth, 20, rng);
    // Refit after each report, warm-started from the previous estimate, as Session does.
    TrustEstimator e;
    TrustParams start = e.initial_guess(reports[0].report);
    std::vector<Report> so_far;
    for (const Report& r : reports) {
      e.add_report(r.successes, r.failures, r.report);
      so_far.push_back(r);
      const TrustFit fit = e.fit(start);
      start = fit.theta;
      EXPECT_GE(fit.log_likelihood, e.log_likelihood(truth) - 1e-9) << "seed " << seed << " reports " << so_far.size();
      EXPECT_GE(fit.log_likelihood, ref_log_likelihood(so_far, truth) - 1e-9) << "seed " << seed;
      EXPECT_TRUE(fit.converged) << "seed " << seed << " reports " << so_far.size();
      EXPECT_LT(my_projected_gradient_norm(e, fit.theta), 1e-6) << "seed " << seed << " reports " << so_far.size();
      EXPECT_LT(fit.projected_gradient_norm, 1e-6);
      EXPECT_NEAR(fit.log_likelihood, e.log_likelihood(fit.theta), 1e-12 * (1 + std::abs(fit.log_likelihood)));
      EXPECT_EQ(fit.log_posterior, fit.log_likelihood);  // maximum likelihood: no prior term
      const Vec4 x = to_vec(fit.theta), lo = e.options().bounds.lower(), hi = e.options().bounds.upper();
      for (int k = 0; k < 4; ++k) {
        EXPECT_GE(x[k], lo[k]);
        EXPECT_LE(x[k], hi[k]);
      }
      EXPECT_GT(fit.iterations, 0);
    }
  }
}

TEST(TrustFit, LongMissionConverges) {
  // 40 sites, θ = the demo participant's (60, 30, 15, 35).
  Rng rng(5);
  const TrustParams truth{60, 30, 15, 35};
  const auto reports = simulate_reports(truth, 40, rng);
  TrustEstimator e = make_estimator(reports);
  const TrustFit fit = e.fit(e.initial_guess(reports[0].report));
  EXPECT_TRUE(fit.converged);
  EXPECT_LT(my_projected_gradient_norm(e, fit.theta), 1e-6);
  EXPECT_GE(fit.log_likelihood, e.log_likelihood(truth) - 1e-9);
  // A cold start from elsewhere reaches the same maximum value.
  const TrustFit other = e.fit({150, 5, 100, 1});
  EXPECT_NEAR(other.log_likelihood, fit.log_likelihood, 1e-7);
}

TEST(TrustFit, MapMovesTowardThePrior) {
  Rng rng(21);
  TrustFitOptions map;
  map.estimation = TrustEstimation::maximum_a_posteriori;
  // Strong Gamma priors with modes (shape − 1)/rate = (30, 30, 10, 10).
  map.prior.shape = {101, 101, 101, 101};
  map.prior.rate = {100.0 / 30, 100.0 / 30, 100.0 / 10, 100.0 / 10};
  const Vec4 mode{30, 30, 10, 10};
  for (int trial = 0; trial < 4; ++trial) {
    const auto reports = simulate_reports({70, 15, 30, 5}, 6, rng);  // far from the prior's mode
    TrustEstimator mle = make_estimator(reports), post = make_estimator(reports, map);
    const TrustFit a = mle.fit(mle.initial_guess(reports[0].report));
    const TrustFit b = post.fit(post.initial_guess(reports[0].report));
    EXPECT_TRUE(b.converged);
    EXPECT_LT(my_projected_gradient_norm(post, b.theta), 1e-6);
    // Optimality of each: the MAP estimate has a higher prior density and a lower likelihood.
    EXPECT_GE(map.prior.log_density(b.theta), map.prior.log_density(a.theta) - 1e-9);
    EXPECT_LE(b.log_likelihood, a.log_likelihood + 1e-9);
    EXPECT_NEAR(b.log_posterior, b.log_likelihood + map.prior.log_density(b.theta), 1e-9);
    // And it is closer to the prior's mode (in log scale).
    double da = 0, db = 0;
    for (int k = 0; k < 4; ++k) {
      da += std::pow(std::log(to_vec(a.theta)[k] / mode[k]), 2);
      db += std::pow(std::log(to_vec(b.theta)[k] / mode[k]), 2);
    }
    EXPECT_LT(db, da) << "trial " << trial;
    // The MAP fit also reaches the maximum of its own objective.
    EXPECT_GE(b.log_posterior, dense_search(post, rng) - 1e-9);
  }
}

TEST(TrustFit, ConvergesOnManyRandomAndExtremeDataSets) {
  // Random small data sets, including slider extremes (0 and 1, clipped to 0.01 and 0.99) and constant
  // reports: every fit converges, and beats the start and a handful of random points.
  Rng rng(4242);
  for (int trial = 0; trial < 150; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const int n = 1 + static_cast<int>(rng.below(15));
    std::vector<Report> reports;
    int s = 0, f = 0;
    const int kind = trial % 3;
    for (int j = 0; j < n; ++j) {
      if (j > 0) (rng.bernoulli(0.5) ? s : f) += 1;
      double t = 0.02 * std::round(50 * rng.uniform());
      if (kind == 1) t = rng.bernoulli(0.5) ? 0.0 : 1.0;
      if (kind == 2) t = 0.5;
      reports.push_back({s, f, t});
    }
    TrustEstimator e = make_estimator(reports);
    const TrustParams start = e.initial_guess(reports[0].report);
    const TrustFit fit = e.fit(start);
    EXPECT_TRUE(fit.converged);
    EXPECT_LT(my_projected_gradient_norm(e, fit.theta), 1e-6);
    EXPECT_TRUE(std::isfinite(fit.log_likelihood));
    EXPECT_GE(fit.log_likelihood, e.log_likelihood(start) - 1e-12);
    for (int i = 0; i < 10; ++i) EXPECT_GE(fit.log_likelihood, e.log_likelihood(random_theta(rng)) - 1e-9);
  }
}

TEST(TrustFit, Errors) {
  TrustEstimator e;
  EXPECT_INVALID_INPUT(e.add_report(0, 0, 1.5), "trust report", "1.5", "[0, 1]");
  EXPECT_INVALID_INPUT(e.add_report(0, 0, -0.1), "trust report", "-0.1");
  EXPECT_INVALID_INPUT(e.add_report(0, 0, std::nan("")), "trust report", "nan");
  EXPECT_THROW(e.fit({}), StateError);
  TrustFitOptions bad;
  bad.report_floor = 0.5;
  bad.report_ceiling = 0.4;
  EXPECT_INVALID_INPUT(TrustEstimator{bad}, "clipping");
  TrustFitOptions bad_bounds;
  bad_bounds.bounds.shape_lo = 0.0;
  EXPECT_INVALID_INPUT(TrustEstimator{bad_bounds}, "bounds");
}

// A cached fit is the fit: the same bits as refitting, found again only for the same options, reports and start.
TEST(TrustFitCache, GivesTheFitBitForBitAndOnlyForTheSameHistory) {
  Rng rng(77);
  const auto reports = simulate_reports({30, 10, 8, 12}, 15, rng);
  const auto cache = std::make_shared<TrustFitCache>();
  const auto run = [&](const std::vector<Report>& rs, TrustFitOptions options, bool cached) {
    TrustEstimator e(options);
    if (cached) e.use_cache(cache);
    std::vector<TrustFit> fits;
    TrustParams theta = e.initial_guess(rs[0].report);
    for (const Report& r : rs) {
      e.add_report(r.successes, r.failures, r.report);
      fits.push_back(e.fit(theta));
      theta = fits.back().theta;
    }
    return fits;
  };
  const auto same = [](const std::vector<TrustFit>& a, const std::vector<TrustFit>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(to_vec(a[i].theta), to_vec(b[i].theta)) << i;
      EXPECT_EQ(a[i].log_likelihood, b[i].log_likelihood) << i;
      EXPECT_EQ(a[i].iterations, b[i].iterations) << i;
      EXPECT_EQ(a[i].converged, b[i].converged) << i;
    }
  };
  const auto plain = run(reports, {}, false);
  same(run(reports, {}, true), plain);
  EXPECT_EQ(cache->hits(), 0u);
  EXPECT_EQ(cache->size(), reports.size());
  same(run(reports, {}, true), plain);  // every fit from the cache
  EXPECT_EQ(cache->hits(), reports.size());

  // Another last report, other options: their own fits (no hit), each equal to its refit.
  auto changed = reports;
  changed.back().report = changed.back().report > 0.5 ? 0.1 : 0.9;
  same(run(changed, {}, true), run(changed, {}, false));
  EXPECT_EQ(cache->hits(), 2 * reports.size() - 1);  // the shared prefix only
  TrustFitOptions map;
  map.estimation = TrustEstimation::maximum_a_posteriori;
  map.prior.shape = {2, 2, 2, 2};
  map.prior.rate = {0.05, 0.05, 0.1, 0.1};
  same(run(reports, map, true), run(reports, map, false));
  EXPECT_EQ(cache->hits(), 2 * reports.size() - 1);
}

// A full cache forgets what it holds; the fits stay the same.
TEST(TrustFitCache, ForgetsWhenFullWithoutChangingAFit) {
  Rng rng(78);
  const auto reports = simulate_reports({20, 20, 10, 10}, 40, rng);
  const auto tiny = std::make_shared<TrustFitCache>(64);  // one fit per shard
  TrustEstimator cached, plain;
  cached.use_cache(tiny);
  TrustParams a = cached.initial_guess(reports[0].report), b = a;
  for (const Report& r : reports) {
    cached.add_report(r.successes, r.failures, r.report);
    plain.add_report(r.successes, r.failures, r.report);
    a = cached.fit(a).theta;
    b = plain.fit(b).theta;
    EXPECT_EQ(to_vec(a), to_vec(b));
  }
  EXPECT_LE(tiny->size(), 64u);
}

}  // namespace
}  // namespace tava

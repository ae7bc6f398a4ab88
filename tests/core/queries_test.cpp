// The one-shot queries of queries.hpp (tava solve / irl / fit-trust, and the Python module).
#include "tava/core/queries.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "reference.hpp"

namespace tava {
namespace {

TEST(Queries, SolveSiteIsTheMdpOfTheSites) {
  // Mdp.OneSiteIsMyopic through the query: K = 1, κ = 0, θ = (3, 2, 1, 3), w = 0.8, s = 0.3.
  const Scenario sc = search_and_threat();
  ModelConfig model;
  model.kappa = 0.0;
  SiteQuery q;
  q.sites_left = 1, q.after_scan = 0.3, q.robot_health_weight = 0.8, q.theta = {3, 2, 1, 3};
  MdpSolution sol = solve_site(sc, model, q);
  EXPECT_NEAR(sol.q[0], -2.32, 1e-12);
  EXPECT_NEAR(sol.q[1], -2.08, 1e-12);
  // Mdp.TwoSitesByHand: [s = 0.3, d = 0.5].
  q.sites_left = 2, q.prior_threat = 0.5;
  sol = solve_site(sc, model, q);
  EXPECT_NEAR(sol.q[0], -4.49875, 1e-12);
  EXPECT_NEAR(sol.q[1], -4.36375, 1e-12);
  // The model weight defaults to the robot's; another one changes the answer (w^r 0.5, ŵ 0.8: −2.2, −4.3).
  q.sites_left = 1, q.robot_health_weight = 0.5, q.model_health_weight = 0.8;
  sol = solve_site(sc, model, q);
  EXPECT_NEAR(sol.q[0], -2.2, 1e-12);
  EXPECT_NEAR(sol.q[1], -4.3, 1e-12);
}

TEST(Queries, SolveSiteNamesTheField) {
  const Scenario sc = search_and_threat();
  const ModelConfig model;
  const auto with = [&](auto change) {
    SiteQuery q;
    q.theta = {60, 30, 15, 35};
    change(q);
    return solve_site(sc, model, q);
  };
  EXPECT_INVALID_INPUT(with([](SiteQuery& q) { q.sites_left = 0; }), "sites_left", "0", "[1, 10000]");
  EXPECT_INVALID_INPUT(with([](SiteQuery& q) { q.after_scan = 1.5; }), "after_scan", "1.5", "[0, 1]");
  EXPECT_INVALID_INPUT(with([](SiteQuery& q) { q.after_scan = std::nan(""); }), "after_scan", "nan");
  EXPECT_INVALID_INPUT(with([](SiteQuery& q) { q.model_health_weight = -0.5; }), "model_health_weight", "-0.5");
  EXPECT_INVALID_INPUT(with([](SiteQuery& q) { q.theta.beta0 = -5; }), "theta.beta0", "-5", "[1e-09, 1e+09]");
  EXPECT_INVALID_INPUT(with([](SiteQuery& q) { q.failures = -1; }), "failures", "-1", "[0, 1000000]");
  ModelConfig bad;
  bad.gamma = 2;
  SiteQuery q;
  EXPECT_INVALID_INPUT(solve_site(sc, bad, q), "gamma", "2", "[0, 1]");
  EXPECT_INVALID_INPUT(search_and_threat_with_costs(-1, 10), "health_cost", "-1", "[0, 1e+06]");
}

TEST(Queries, ObserveChoiceClipsTheTrustLikeAReport) {
  // WeightBelief.OneObservationDisuseByHand through the query; trust 1 is clipped to 0.99, so a disagreement
  // is still possible and updates.
  const Scenario sc = search_and_threat();
  ModelConfig model;
  model.behaviour = BehaviourModel::disuse;
  auto grid = std::make_shared<const WeightGrid>(2, 0.25);
  WeightBelief b = WeightBelief::uniform(grid);
  ASSERT_TRUE(observe_choice(b, sc, model, {0, 1, 0.4, 0.5}, "obs"));
  EXPECT_NEAR(b.mean()[0], 0.875, 1e-12);
  WeightBelief c = WeightBelief::uniform(grid);
  EXPECT_TRUE(observe_choice(c, sc, ModelConfig{}, {0, 1, 1.0, 0.5}, "obs"));
  EXPECT_INVALID_INPUT(observe_choice(c, sc, model, {0, 2, 0.5, 0.5}, "obs #3"), "obs #3 action", "2", "0 or 1");
  EXPECT_INVALID_INPUT(observe_choice(c, sc, model, {0, 1, 1.5, 0.5}, "obs"), "obs trust", "1.5", "[0, 1]");
}

TEST(Queries, FitTrustReportsCountsInOrder) {
  const std::vector<TrustReport> reports{{1, 0.7}, {1, 0.74}, {0, 0.5}, {1, 0.66}};
  const TrustReportsFit r = fit_trust_reports({}, 0.6, reports);
  EXPECT_EQ(r.successes, 3);
  EXPECT_EQ(r.failures, 1);
  EXPECT_TRUE(r.fit.converged);
  EXPECT_NEAR(r.start.alpha0, 60.0, 1e-12);  // the initial guess 100·t0
  // The same reports through the estimator by hand give the same fit.
  TrustEstimator e;
  e.add_report(0, 0, 0.6);
  e.add_report(1, 0, 0.7), e.add_report(2, 0, 0.74), e.add_report(2, 1, 0.5), e.add_report(3, 1, 0.66);
  const TrustFit by_hand = e.fit(e.initial_guess(0.6));
  EXPECT_EQ(r.fit.theta.alpha0, by_hand.theta.alpha0);
  EXPECT_EQ(r.fit.theta.v_f, by_hand.theta.v_f);
  EXPECT_INVALID_INPUT(fit_trust_reports({}, -0.1, {}), "initial", "-0.1", "[0, 1]");
  const std::vector<TrustReport> bad{{1, 0.7}, {2, 0.5}};
  EXPECT_INVALID_INPUT(fit_trust_reports({}, 0.5, bad), "reports site 2 performance", "2");
}

}  // namespace
}  // namespace tava

// Known answers for m = 3 objectives and n = 3 actions (model.md §8, issue 13): the MDP of §5 at one and
// two sites, π_a and p_j with ties, the IRL posterior of §6 after one observation, the weight grid over
// the 3-simplex, and a Session over a few sites. Every expected value is worked out by hand in a comment.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <set>
#include <vector>

#include "tava/core/irl.hpp"
#include "tava/core/mdp.hpp"
#include "tava/core/session.hpp"

namespace tava {
namespace {

using BM = BehaviourModel;

// Objectives health / time / battery, actions 0 alone / 1 drone / 2 armored. Model costs [outcome][action]:
//   health   no threat (0, 0, 0),  threat (12, 4, 0)
//   time     (0, 2, 4) either way
//   battery  (0, 2, 0) either way (the drone's)
// World costs: health (0, 0, 0) / (5, 2, 0) points, time (20, 25, 35) s, battery (0, 10, 0) %.
Scenario alone_drone_armored() {
  Objective health{"health", "points", 100.0, {{0, 0, 0}, {12, 4, 0}}, {{0, 0, 0}, {5, 2, 0}}, /*floored*/ true};
  Objective time{"time", "s", 1500.0, {{0, 2, 4}, {0, 2, 4}}, {{20, 25, 35}, {20, 25, 35}}};
  Objective battery{"battery", "%", 100.0, {{0, 2, 0}, {0, 2, 0}}, {{0, 10, 0}, {0, 10, 0}}};
  return Scenario("alone-drone-armored", {"alone", "drone", "armored"}, {health, time, battery});
}

// κ = ln 2 makes the softmax of integer expected rewards a ratio of powers of 2: exp(κ·x) = 2^x.
const double kLn2 = std::log(2.0);

// ŵ = (½, ¼, ¼): R(0, ·) = −(0, ¼·2 + ¼·2, ¼·4) = (0, −1, −1);
//                R(1, ·) = −(½·12, ½·4 + 1, 1) = (−6, −3, −1).
const Weights kHalfQuarterQuarter{0.5, 0.25, 0.25};

MdpSolution solve(const Scenario& sc, std::vector<double> threats, TrustParams theta, const Weights& robot,
                  const Weights& model, BM behaviour, double kappa, double gamma) {
  MdpSolver solver(sc);
  return solver.solve({threats, theta, 0, 0, robot, model, behaviour, kappa, gamma});
}

void expect_q(const MdpSolution& sol, const std::vector<double>& q) {
  ASSERT_EQ(sol.q.size(), q.size());
  for (std::size_t a = 0; a < q.size(); ++a) EXPECT_NEAR(sol.q[a], q[a], 1e-12) << "action " << a;
}

TEST(MultiObjectiveMdp, OneSiteIsTheImmediateReward) {
  const Scenario sc = alone_drone_armored();
  // K = 1: Q_a(0, 0) = ρ_a. θ = (3, 2, 1, 3), no history: τ = 3/5. s = ½ and ŵ = (½, ¼, ¼):
  // E R^ŵ = ½·(0, −1, −1) + ½·(−6, −3, −1) = (−3, −2, −1); with κ = ln 2, q ∝ (1/8, 1/4, 1/2) → (1/7, 2/7, 4/7).
  //
  // w^r = ŵ: Σ_b q_b E R^r(b) = (−3 − 4 − 4)/7 = −11/7, ρ_a = ⅗·E R^r(a) + ⅖·(−11/7):
  //   ρ_0 = −1.8 − 4.4/7 = −17/7,  ρ_1 = −1.2 − 4.4/7 = −12.8/7,  ρ_2 = −0.6 − 4.4/7 = −8.6/7 → armored.
  MdpSolution sol = solve(sc, {0.5}, {3, 2, 1, 3}, kHalfQuarterQuarter, kHalfQuarterQuarter,
                          BM::bounded_rationality_disuse, kLn2, 0.9);
  expect_q(sol, {-17.0 / 7, -12.8 / 7, -8.6 / 7});
  EXPECT_EQ(sol.recommendation, 2);
  EXPECT_NEAR(sol.trust, 0.6, 1e-15);
  // w^r = (0, 1, 0), time only: E R^r = (0, −2, −4), Σ_b q_b E R^r(b) = (0 − 4 − 16)/7 = −20/7,
  //   ρ = (0, −1.2, −2.4) − 8/7 = (−8/7, −16.4/7, −24.8/7) → alone.
  sol = solve(sc, {0.5}, {3, 2, 1, 3}, {0, 1, 0}, kHalfQuarterQuarter, BM::bounded_rationality_disuse, kLn2, 0.9);
  expect_q(sol, {-8.0 / 7, -16.4 / 7, -24.8 / 7});
  EXPECT_EQ(sol.recommendation, 0);
  // w^r = (0, 0, 1), battery only: E R^r = (0, −2, 0), Σ_b q_b E R^r(b) = −4/7,
  //   ρ = (0, −1.2, 0) − 1.6/7: alone and armored tie exactly, and a tie recommends the lowest index.
  sol = solve(sc, {0.5}, {3, 2, 1, 3}, {0, 0, 1}, kHalfQuarterQuarter, BM::bounded_rationality_disuse, kLn2, 0.9);
  expect_q(sol, {-1.6 / 7, -1.2 - 1.6 / 7, -1.6 / 7});
  EXPECT_EQ(sol.q[0], sol.q[2]);
  EXPECT_EQ(sol.recommendation, 0);
  // The other behaviour models at w^r = ŵ (E R = (−3, −2, −1)), "not following" being
  //   reverse psychology: uniform over the other two: ρ = ⅗·(−3, −2, −1) + ⅖·(−1.5, −2, −2.5) = (−2.4, −2, −1.6);
  //   disuse: ŵ's myopic best, armored (−1):         ρ = ⅗·(−3, −2, −1) + ⅖·(−1) = (−2.2, −1.6, −1).
  sol = solve(sc, {0.5}, {3, 2, 1, 3}, kHalfQuarterQuarter, kHalfQuarterQuarter, BM::reverse_psychology, kLn2, 0.9);
  expect_q(sol, {-2.4, -2.0, -1.6});
  sol = solve(sc, {0.5}, {3, 2, 1, 3}, kHalfQuarterQuarter, kHalfQuarterQuarter, BM::disuse, kLn2, 0.9);
  expect_q(sol, {-2.2, -1.6, -1.0});
}

TEST(MultiObjectiveMdp, TwoSitesLookAheadChangesTheRecommendation) {
  const Scenario sc = alone_drone_armored();
  // θ = (1, 1, 1, 1), w^r = ŵ = (½, ¼, ¼), κ = 0 (q = ⅓ each), γ = 0.9, threat levels [s = ¼, d = 1].
  // Stage 1 (d = 1): E R = R(1, ·) = (−6, −3, −1), mean −10/3; armored is best at every trust:
  //   after a success τ(1, 1) = 2/3: V = ⅔·(−1) + ⅓·(−10/3) = −16/9
  //   after a failure τ(1, 0) = 1/3: V = ⅓·(−1) + ⅔·(−10/3) = −23/9
  // Stage 0 (s = ¼, τ = ½): E R = ¾·(0, −1, −1) + ¼·(−6, −3, −1) = (−1.5, −1.5, −1), mean −4/3:
  //   ρ = ½·(−1.5, −1.5, −1) − 2/3 = (−17/12, −17/12, −7/6)
  //   π at s = ¼: no threat → alone is best (0 > −1), threat → armored (−1 > −3 > −6): π = (¾, 0, ¼)
  //   Q_0 = −17/12 + 0.9·(¾·(−16/9) + ¼·(−23/9)) = −17/12 − 1.775
  //   Q_1 = −17/12 + 0.9·(−23/9)                   = −17/12 − 2.3
  //   Q_2 = −7/6   + 0.9·(¼·(−16/9) + ¾·(−23/9)) = −7/6 − 2.125
  // The myopic choice is armored (ρ_2 largest), but alone counts as a success more often (π_0 = ¾), which
  // buys trust for the next site: Q_0 = −3.19167 > Q_2 = −3.29167.
  MdpSolution sol = solve(sc, {0.25, 1.0}, {1, 1, 1, 1}, kHalfQuarterQuarter, kHalfQuarterQuarter,
                          BM::bounded_rationality_disuse, 0.0, 0.9);
  expect_q(sol, {-17.0 / 12 - 1.775, -17.0 / 12 - 2.3, -7.0 / 6 - 2.125});
  EXPECT_EQ(sol.recommendation, 0);
  EXPECT_NEAR(sol.trust, 0.5, 1e-15);
  // γ = 0: the first site alone, Q = ρ, and the recommendation is the myopic one.
  sol = solve(sc, {0.25, 1.0}, {1, 1, 1, 1}, kHalfQuarterQuarter, kHalfQuarterQuarter, BM::bounded_rationality_disuse,
              0.0, 0.0);
  expect_q(sol, {-17.0 / 12, -17.0 / 12, -7.0 / 6});
  EXPECT_EQ(sol.recommendation, 2);
}

TEST(MultiObjectiveSuccess, StrictExpectationAndTiedRealizations) {
  const Scenario sc = alone_drone_armored();
  std::vector<double> pi(3);
  // ŵ = (½, ¼, ¼): no threat → alone strictly best, threat → armored strictly best; drone never.
  success_probabilities(sc, kHalfQuarterQuarter, 0.25, pi);
  EXPECT_NEAR(pi[0], 0.75, 1e-12);
  EXPECT_NEAR(pi[1], 0.0, 1e-12);
  EXPECT_NEAR(pi[2], 0.25, 1e-12);
  EXPECT_TRUE(recommendation_succeeded(sc, kHalfQuarterQuarter, 0, 0));
  EXPECT_FALSE(recommendation_succeeded(sc, kHalfQuarterQuarter, 0, 1));
  EXPECT_FALSE(recommendation_succeeded(sc, kHalfQuarterQuarter, 0, 2));
  EXPECT_TRUE(recommendation_succeeded(sc, kHalfQuarterQuarter, 1, 2));

  // w = (1, 0, 0), health only: no threat → R = (0, 0, 0), a three-way tie (no strict success, every
  // realized choice a success); threat → R = (−12, −4, 0), armored. π = (0, 0, d) at d = 0.4.
  const Weights health{1, 0, 0};
  success_probabilities(sc, health, 0.4, pi);
  EXPECT_NEAR(pi[0], 0.0, 1e-12);
  EXPECT_NEAR(pi[1], 0.0, 1e-12);
  EXPECT_NEAR(pi[2], 0.4, 1e-12);
  for (int a = 0; a < 3; ++a) EXPECT_TRUE(recommendation_succeeded(sc, health, 0, a)) << "action " << a;
  EXPECT_FALSE(recommendation_succeeded(sc, health, 1, 0));
  EXPECT_FALSE(recommendation_succeeded(sc, health, 1, 1));
  EXPECT_TRUE(recommendation_succeeded(sc, health, 1, 2));

  // w = (⅓, ⅔, 0): threat → R = −(4, 4/3 + 4/3, 8/3) = (−4, −8/3, −8/3), drone and armored tie (equal up to
  // round-off, within the scenario's tolerance); no threat → R = (0, −4/3, −8/3), alone.
  // π = (1 − d, 0, 0) at d = 0.4.
  const Weights third{1.0 / 3, 2.0 / 3, 0};
  success_probabilities(sc, third, 0.4, pi);
  EXPECT_NEAR(pi[0], 0.6, 1e-12);
  EXPECT_NEAR(pi[1], 0.0, 1e-12);
  EXPECT_NEAR(pi[2], 0.0, 1e-12);
  EXPECT_FALSE(recommendation_succeeded(sc, third, 1, 0));
  EXPECT_TRUE(recommendation_succeeded(sc, third, 1, 1));
  EXPECT_TRUE(recommendation_succeeded(sc, third, 1, 2));
  EXPECT_TRUE(recommendation_succeeded(sc, third, 0, 0));
  EXPECT_FALSE(recommendation_succeeded(sc, third, 0, 1));
  EXPECT_FALSE(recommendation_succeeded(sc, third, 0, 2));
}

TEST(MultiObjectiveIrl, PosteriorAfterOneObservationByHand) {
  const Scenario sc = alone_drone_armored();
  // Grid step ½ on the 3-simplex: 6 points. At s = ½, E cost(a) = w_h·(6, 2, 0) + w_t·(0, 2, 4) + w_b·(0, 2, 0):
  //   w = (0, 0, 1):   E R = (0, −2, 0)    q ∝ (1, ¼, 1)      = (4/9, 1/9, 4/9)
  //   w = (0, ½, ½):   E R = (0, −2, −2)   q ∝ (1, ¼, ¼)      = (2/3, 1/6, 1/6)
  //   w = (0, 1, 0):   E R = (0, −2, −4)   q ∝ (1, ¼, 1/16)   = (16/21, 4/21, 1/21)
  //   w = (½, 0, ½):   E R = (−3, −2, 0)   q ∝ (⅛, ¼, 1)      = (1/11, 2/11, 8/11)
  //   w = (½, ½, 0):   E R = (−3, −2, −2)  q ∝ (⅛, ¼, ¼)      = (1/5, 2/5, 2/5)
  //   w = (1, 0, 0):   E R = (−6, −2, 0)   q ∝ (1/64, ¼, 1)   = (1/81, 16/81, 64/81)
  // (κ = ln 2). The robot recommends armored (2), the human goes alone (0), trust ½:
  //   P(a^h = 0 | a^r = 2, ½; w) = ½·q_0(w) = (2/9, 1/3, 8/21, 1/22, 1/10, 1/162),
  // and from the uniform prior b'(w) = P(w) / Σ P ≈ (0.2042, 0.3063, 0.3501, 0.0418, 0.0919, 0.0057).
  const auto grid = std::make_shared<const WeightGrid>(3, 0.5);
  ASSERT_EQ(grid->size(), 6u);
  const std::vector<std::vector<double>> points{{0, 0, 1},     {0, 0.5, 0.5}, {0, 1, 0},
                                                {0.5, 0, 0.5}, {0.5, 0.5, 0}, {1, 0, 0}};
  for (std::size_t i = 0; i < 6; ++i)
    for (int j = 0; j < 3; ++j) ASSERT_EQ(grid->point(i)[j], points[i][j]) << "point " << i;
  const double likelihood[6] = {2.0 / 9, 1.0 / 3, 8.0 / 21, 1.0 / 22, 1.0 / 10, 1.0 / 162};
  double z = 0.0;
  for (double l : likelihood) z += l;

  WeightBelief b = WeightBelief::uniform(grid);
  ASSERT_TRUE(b.update(sc, BM::bounded_rationality_disuse, kLn2, 2, 0, 0.5, 0.5));
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(b.probabilities()[i], likelihood[i] / z, 1e-12) << "point " << i;
  // Posterior mean Σ_w b'(w)·w ≈ (0.0725, 0.5492, 0.3783):
  //   health  (½·1/22 + ½·1/10 + 1/162) / Σ,  time  (½·1/3 + 8/21 + ½·1/10) / Σ,  battery  (2/9 + ½·1/3 + ½·1/22) / Σ
  const Weights mean = b.mean();
  ASSERT_EQ(mean.size(), 3u);
  EXPECT_NEAR(mean[0], (0.5 / 22 + 0.5 / 10 + 1.0 / 162) / z, 1e-12);
  EXPECT_NEAR(mean[1], (0.5 / 3 + 8.0 / 21 + 0.5 / 10) / z, 1e-12);
  EXPECT_NEAR(mean[2], (2.0 / 9 + 0.5 / 3 + 0.5 / 22) / z, 1e-12);
  EXPECT_NEAR(mean[0], 0.0725, 1e-4);
  EXPECT_NEAR(mean[1], 0.5492, 1e-4);
  EXPECT_NEAR(mean[2], 0.3783, 1e-4);

  // Following instead (a^h = a^r = 2): P = ½ + ½·q_2(w) = (13/18, 7/12, 11/21, 19/22, 7/10, 145/162).
  const double follow[6] = {13.0 / 18, 7.0 / 12, 11.0 / 21, 19.0 / 22, 7.0 / 10, 145.0 / 162};
  double zf = 0.0;
  for (double l : follow) zf += l;
  WeightBelief f = WeightBelief::uniform(grid);
  ASSERT_TRUE(f.update(sc, BM::bounded_rationality_disuse, kLn2, 2, 2, 0.5, 0.5));
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(f.probabilities()[i], follow[i] / zf, 1e-12) << "point " << i;
}

TEST(MultiObjectiveGrid, ThreeObjectivesAtTheDefaultStep) {
  // Compositions of 20 steps of 0.05 into 3 parts: C(20 + 2, 2) = 22·21/2 = 231 points.
  const WeightGrid g(3, 0.05);
  ASSERT_EQ(g.size(), 231u);
  EXPECT_EQ(g.divisions(), 20);
  std::set<std::vector<long>> seen;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const auto w = g.point(i);
    EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-12) << "point " << i;
    EXPECT_EQ(g.count(i, 0) + g.count(i, 1) + g.count(i, 2), 20) << "point " << i;
    for (int j = 0; j < 3; ++j) EXPECT_EQ(w[j], static_cast<double>(g.count(i, j)) / 20.0) << "point " << i;
    seen.insert({g.count(i, 0), g.count(i, 1), g.count(i, 2)});
    EXPECT_EQ(g.find(w), i);
  }
  EXPECT_EQ(seen.size(), 231u);  // every point once
}

TEST(MultiObjectiveSession, InvariantsOverAScriptedMission) {
  // Six sites with the scripted (action, threat) pairs below and world costs health (0,0,0)/(5,2,0),
  // time (20, 25, 35), battery (0, 10, 0):
  //   site:        0        1        2         3        4        5
  //   (a, D):   (0, 1)   (1, 1)   (2, 0)    (1, 0)   (0, 0)   (2, 1)
  //   health:      5        7        7         7        7        7
  //   time:       20       45       80       105      125      160
  //   battery:     0       10       10        20       20       20
  const struct {
    int action, threat;
    double after_scan, report;
  } script[6] = {{0, 1, 0.8, 0.4}, {1, 1, 0.6, 0.5},   {2, 0, 0.1, 0.62},
                 {1, 0, 0.3, 0.7}, {0, 0, 0.05, 0.76}, {2, 1, 0.9, 0.7}};
  const double spent[6][3] = {{5, 20, 0}, {7, 45, 10}, {7, 80, 10}, {7, 105, 20}, {7, 125, 20}, {7, 160, 20}};

  for (Strategy strategy : {Strategy::non_learner, Strategy::non_adaptive_learner, Strategy::adaptive_learner}) {
    SCOPED_TRACE(std::string(to_string(strategy)));
    SessionConfig config;
    config.scenario = std::make_shared<const Scenario>(alone_drone_armored());
    config.strategy = strategy;
    config.model.grid_step = 0.25;
    config.model.kappa = kLn2;
    config.prior = std::make_shared<const WeightBelief>(
        WeightBelief::uniform(std::make_shared<const WeightGrid>(3, config.model.grid_step)));
    config.prior_threats = {0.5, 0.5, 0.25, 0.5, 0.75, 0.5};
    Session session(config, 0.6);
    // The uniform prior's mean, the robot's own weights: (⅓, ⅓, ⅓).
    for (double w : session.robot_weights()) EXPECT_NEAR(w, 1.0 / 3, 1e-15);

    for (int i = 0; i < 6; ++i) {
      SCOPED_TRACE("site " + std::to_string(i));
      const Prompt& p = session.prompt(script[i].after_scan);
      ASSERT_EQ(p.q.size(), 3u);
      int best = 0;  // the first argmax of Q
      for (int a = 1; a < 3; ++a)
        if (p.q[a] > p.q[best]) best = a;
      EXPECT_EQ(p.recommendation, best);
      EXPECT_GT(p.trust_estimate, 0.0);
      EXPECT_LT(p.trust_estimate, 1.0);
      EXPECT_NEAR(p.optimized_weights[0] + p.optimized_weights[1] + p.optimized_weights[2], 1.0, 1e-12);

      const SiteRecord r = session.submit({script[i].action, script[i].threat, script[i].report});
      ASSERT_EQ(r.world_spent.size(), 3u);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(r.world_spent[k], spent[i][k]) << "objective " << k;
      ASSERT_EQ(r.weight_estimate.size(), 3u);
      double sum = 0.0;
      for (double w : r.weight_estimate) {
        EXPECT_GE(w, 0.0);
        EXPECT_LE(w, 1.0);
        sum += w;
      }
      EXPECT_NEAR(sum, 1.0, 1e-12);
      double mass = 0.0;
      for (double b : session.belief().probabilities()) mass += b;
      EXPECT_NEAR(mass, 1.0, 1e-12);
      EXPECT_EQ(r.belief_updated, strategy != Strategy::non_learner);
      if (strategy == Strategy::non_learner) {
        for (double w : r.weight_estimate) EXPECT_NEAR(w, 1.0 / 3, 1e-15);
      }
      // p_i with the weights the strategy believes in (model.md §6): w^r, or ŵ after this site's update.
      const Weights& believed = strategy == Strategy::non_learner ? session.robot_weights() : r.weight_estimate;
      EXPECT_EQ(r.success, recommendation_succeeded(*config.scenario, believed, r.threat, r.recommendation));
    }
    EXPECT_TRUE(session.finished());
    EXPECT_EQ(session.successes() + session.failures(), 6);
  }
}

}  // namespace
}  // namespace tava

// The trust-aware MDP (model.md §5): p_j and π_a, missions solved by hand, and backward induction against
// a brute-force expectimax over the tree of histories.
#include "tava/core/mdp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "reference.hpp"

namespace tava {
namespace {

using BM = BehaviourModel;
using test::ref_action_probs;
using test::ref_expected;
using test::ref_pi;

std::vector<double> pi_of(const Scenario& sc, const Weights& w, double d) {
  std::vector<double> out(sc.num_actions());
  success_probabilities(sc, w, d, out);
  return out;
}

TEST(Performance, RealizedSuccessTiesCount) {
  const Scenario sc = search_and_threat();
  const Weights w{0.8, 0.2};
  // D = 1: R(1, 0) = −8 < R(1, 1) = −2, so only "use the robot" succeeds.
  EXPECT_FALSE(recommendation_succeeded(sc, w, 1, 0));
  EXPECT_TRUE(recommendation_succeeded(sc, w, 1, 1));
  // D = 0: R(0, 0) = 0 > R(0, 1) = −2.
  EXPECT_TRUE(recommendation_succeeded(sc, w, 0, 0));
  EXPECT_FALSE(recommendation_succeeded(sc, w, 0, 1));
  // Ties count as success: w = (0.5, 0.5) at D = 1 gives −5 for both actions.
  EXPECT_TRUE(recommendation_succeeded(sc, Weights{0.5, 0.5}, 1, 0));
  EXPECT_TRUE(recommendation_succeeded(sc, Weights{0.5, 0.5}, 1, 1));
  // w = (1, 0) at D = 0: both cost nothing.
  EXPECT_TRUE(recommendation_succeeded(sc, Weights{1.0, 0.0}, 0, 0));
  EXPECT_TRUE(recommendation_succeeded(sc, Weights{1.0, 0.0}, 0, 1));
  // Three actions, w = (0.5, 0.3, 0.2): D = 1 rewards (−5.2, −4.1, −3.4), D = 0 rewards (0, −2.1, −3.4).
  const Scenario s3 = test::three_by_three();
  const Weights w3{0.5, 0.3, 0.2};
  EXPECT_FALSE(recommendation_succeeded(s3, w3, 1, 0));
  EXPECT_FALSE(recommendation_succeeded(s3, w3, 1, 1));
  EXPECT_TRUE(recommendation_succeeded(s3, w3, 1, 2));
  EXPECT_TRUE(recommendation_succeeded(s3, w3, 0, 0));
  EXPECT_FALSE(recommendation_succeeded(s3, w3, 0, 2));
}

TEST(Performance, ExpectedSuccessIsStrict) {
  const Scenario sc = search_and_threat();
  // ŵ = (0.8, 0.2): ŵ_h·H = 8 > ŵ_t·C = 2 > 0.  π_0 = (1 − d)·1 = 0.7, π_1 = d·1 = 0.3 at d = 0.3
  auto pi = pi_of(sc, Weights{0.8, 0.2}, 0.3);
  EXPECT_NEAR(pi[0], 0.7, 1e-12);
  EXPECT_NEAR(pi[1], 0.3, 1e-12);
  // ŵ = (0.3, 0.7): 3 < 7, so π_0 = d + (1 − d) = 1, π_1 = 0
  pi = pi_of(sc, Weights{0.3, 0.7}, 0.3);
  EXPECT_NEAR(pi[0], 1.0, 1e-12);
  EXPECT_NEAR(pi[1], 0.0, 1e-12);
  // ŵ = (0.5, 0.5): 5 = 5 is a tie at D = 1, which does not count: π_0 = 0.7, π_1 = 0
  pi = pi_of(sc, Weights{0.5, 0.5}, 0.3);
  EXPECT_NEAR(pi[0], 0.7, 1e-12);
  EXPECT_NEAR(pi[1], 0.0, 1e-12);
  // ŵ = (1, 0): at D = 0 both actions cost nothing (a tie): π_0 = 0, π_1 = d
  pi = pi_of(sc, Weights{1.0, 0.0}, 0.3);
  EXPECT_NEAR(pi[0], 0.0, 1e-12);
  EXPECT_NEAR(pi[1], 0.3, 1e-12);
  // Three actions, (0.5, 0.3, 0.2), d = 0.4: D = 0 → walk, D = 1 → robot.
  pi = pi_of(test::three_by_three(), Weights{0.5, 0.3, 0.2}, 0.4);
  EXPECT_NEAR(pi[0], 0.6, 1e-12);
  EXPECT_NEAR(pi[1], 0.0, 1e-12);
  EXPECT_NEAR(pi[2], 0.4, 1e-12);
}

TEST(Performance, TwoActionClosedForm) {
  // model.md: π_0 = d·[ŵ_h H < ŵ_t C] + (1 − d)·[ŵ_t C > 0], π_1 = d·[ŵ_h H > ŵ_t C] + (1 − d)·[ŵ_t C < 0]
  const Scenario sc = search_and_threat();
  Rng rng(3);
  for (int i = 0; i <= 100; ++i) {
    const double wh = i / 100.0, d = rng.uniform();
    const Weights w{wh, 1 - wh};
    const double h = wh * 10, c = (1 - wh) * 10;
    const auto pi = pi_of(sc, w, d);
    EXPECT_NEAR(pi[0], d * (h < c) + (1 - d) * (c > 0), 1e-12) << "w_h " << wh;
    EXPECT_NEAR(pi[1], d * (h > c) + (1 - d) * (c < 0), 1e-12) << "w_h " << wh;
  }
}

MdpSolution solve(const Scenario& sc, std::vector<double> threats, TrustParams theta, int s, int f, Weights wr,
                  Weights wm, BM model, double kappa, double gamma) {
  MdpSolver solver(sc);
  return solver.solve({threats, theta, s, f, wr, wm, model, kappa, gamma});
}

TEST(Mdp, OneSiteIsMyopic) {
  const Scenario sc = search_and_threat();
  // θ = (3, 2, ·, ·), no history: τ = 3/5 = 0.6. w^r = ŵ = (0.8, 0.2), s = 0.3: E R = (−2.4, −2).
  // κ = 0 (q = ½, ½): ρ_0 = 0.6·(−2.4) + 0.4·(−2.2) = −2.32, ρ_1 = 0.6·(−2) + 0.4·(−2.2) = −2.08.
  MdpSolution sol =
      solve(sc, {0.3}, {3, 2, 1, 3}, 0, 0, {0.8, 0.2}, {0.8, 0.2}, BM::bounded_rationality_disuse, 0.0, 0.9);
  ASSERT_EQ(sol.q.size(), 2u);
  EXPECT_NEAR(sol.q[0], -2.32, 1e-12);
  EXPECT_NEAR(sol.q[1], -2.08, 1e-12);
  EXPECT_EQ(sol.recommendation, 1);
  EXPECT_NEAR(sol.trust, 0.6, 1e-15);
  // κ = 0.2: q_0 = 1 / (1 + e^{0.08}); ρ_0 = 0.6·(−2.4) + 0.4·(q_0·(−2.4) + (1 − q_0)·(−2)).
  const double q0 = 1 / (1 + std::exp(0.08));
  sol = solve(sc, {0.3}, {3, 2, 1, 3}, 0, 0, {0.8, 0.2}, {0.8, 0.2}, BM::bounded_rationality_disuse, 0.2, 0.9);
  EXPECT_NEAR(sol.q[0], 0.6 * -2.4 + 0.4 * (q0 * -2.4 + (1 - q0) * -2.0), 1e-12);
  EXPECT_NEAR(sol.q[1], 0.6 * -2.0 + 0.4 * (q0 * -2.4 + (1 - q0) * -2.0), 1e-12);
  // The robot's reward differs from the model's: w^r = (0.5, 0.5), ŵ = (0.8, 0.2), κ = 0.
  // E R^r = (−1.5, −5): ρ_0 = 0.6·(−1.5) + 0.4·(−3.25) = −2.2, ρ_1 = 0.6·(−5) + 0.4·(−3.25) = −4.3.
  sol = solve(sc, {0.3}, {3, 2, 1, 3}, 0, 0, {0.5, 0.5}, {0.8, 0.2}, BM::bounded_rationality_disuse, 0.0, 0.9);
  EXPECT_NEAR(sol.q[0], -2.2, 1e-12);
  EXPECT_NEAR(sol.q[1], -4.3, 1e-12);
  EXPECT_EQ(sol.recommendation, 0);
  // Disuse with ŵ: ŵ's myopic best is 1 (−2 > −2.4): ρ_0 = 0.6·(−1.5) + 0.4·(−5) = −2.9, ρ_1 = −5.
  sol = solve(sc, {0.3}, {3, 2, 1, 3}, 0, 0, {0.5, 0.5}, {0.8, 0.2}, BM::disuse, 0.2, 0.9);
  EXPECT_NEAR(sol.q[0], -2.9, 1e-12);
  EXPECT_NEAR(sol.q[1], -5.0, 1e-12);
  // Reverse psychology: ρ_0 = 0.6·(−1.5) + 0.4·(−5) = −2.9, ρ_1 = 0.6·(−5) + 0.4·(−1.5) = −3.6.
  sol = solve(sc, {0.3}, {3, 2, 1, 3}, 0, 0, {0.5, 0.5}, {0.8, 0.2}, BM::reverse_psychology, 0.2, 0.9);
  EXPECT_NEAR(sol.q[0], -2.9, 1e-12);
  EXPECT_NEAR(sol.q[1], -3.6, 1e-12);
  // History enters the trust: θ = (3, 2, 1, 3), S = 2, F = 1: τ = 5 / (5 + 5) = 0.5.
  sol = solve(sc, {0.3}, {3, 2, 1, 3}, 2, 1, {0.8, 0.2}, {0.8, 0.2}, BM::bounded_rationality_disuse, 0.0, 0.9);
  EXPECT_NEAR(sol.trust, 0.5, 1e-15);
  EXPECT_NEAR(sol.q[0], 0.5 * -2.4 + 0.5 * -2.2, 1e-12);
}

TEST(Mdp, TwoSitesByHand) {
  const Scenario sc = search_and_threat();
  // θ = (3, 2, 1, 3), w^r = ŵ = (0.8, 0.2), κ = 0, γ = 0.9, threat levels [s = 0.3, d = 0.5].
  // Stage 1 (d = 0.5, E R = (−4, −2), mean −3):
  //   after a success τ(1, 1) = 4/6: ρ_0 = ⅔·(−4) + ⅓·(−3) = −11/3, ρ_1 = ⅔·(−2) + ⅓·(−3) = −7/3 → V = −7/3
  //   after a failure τ(1, 0) = 3/8: ρ_0 = −3.375, ρ_1 = ⅜·(−2) + ⅝·(−3) = −2.625 → V = −2.625
  // Stage 0 (τ = 0.6): ρ = (−2.32, −2.08); π = (0.7, 0.3) (see ExpectedSuccessIsStrict)
  //   Q_0 = −2.32 + 0.9·(0.7·(−7/3) + 0.3·(−2.625)) = −2.32 − 2.17875 = −4.49875
  //   Q_1 = −2.08 + 0.9·(0.3·(−7/3) + 0.7·(−2.625)) = −2.08 − 2.28375 = −4.36375
  const MdpSolution sol =
      solve(sc, {0.3, 0.5}, {3, 2, 1, 3}, 0, 0, {0.8, 0.2}, {0.8, 0.2}, BM::bounded_rationality_disuse, 0.0, 0.9);
  EXPECT_NEAR(sol.q[0], -4.49875, 1e-12);
  EXPECT_NEAR(sol.q[1], -4.36375, 1e-12);
  EXPECT_EQ(sol.recommendation, 1);
  // γ = 0 reduces to the first site alone.
  const MdpSolution myopic =
      solve(sc, {0.3, 0.5}, {3, 2, 1, 3}, 0, 0, {0.8, 0.2}, {0.8, 0.2}, BM::bounded_rationality_disuse, 0.0, 0.0);
  EXPECT_NEAR(myopic.q[0], -2.32, 1e-12);
  EXPECT_NEAR(myopic.q[1], -2.08, 1e-12);
}

TEST(Mdp, TiesRecommendZero) {
  const Scenario sc = search_and_threat();
  // w = (0.5, 0.5) and d = 1 everywhere: E R = (−5, −5) and π = (0, 0) for both actions, so Q_0 = Q_1.
  MdpSolution sol = solve(sc, {1.0, 1.0, 1.0}, {10, 10, 5, 5}, 0, 0, {0.5, 0.5}, {0.5, 0.5},
                          BM::bounded_rationality_disuse, 0.2, 0.9);
  EXPECT_NEAR(sol.q[0], sol.q[1], 1e-12);
  EXPECT_EQ(sol.recommendation, 0);
  // A scenario without costs: every Q is 0.
  Objective free{"x", "u", 1.0, {{0, 0, 0}, {0, 0, 0}}, {{0, 0, 0}, {0, 0, 0}}};
  const Scenario none("free", {"a", "b", "c"}, {free});
  sol = solve(none, {0.5, 0.5}, {10, 10, 5, 5}, 0, 0, {1.0}, {1.0}, BM::bounded_rationality_disuse, 0.2, 0.9);
  EXPECT_EQ(sol.q, (std::vector<double>{0.0, 0.0, 0.0}));
  EXPECT_EQ(sol.recommendation, 0);
  // Actions 1 and 2 identical and better than 0: the lowest index of the tie, 1.
  Objective cost{"x", "u", 1.0, {{5, 1, 1}, {5, 1, 1}}, {{5, 1, 1}, {5, 1, 1}}};
  const Scenario twins("twins", {"a", "b", "c"}, {cost});
  sol = solve(twins, {0.5, 0.5}, {10, 10, 5, 5}, 0, 0, {1.0}, {1.0}, BM::bounded_rationality_disuse, 0.2, 0.9);
  EXPECT_EQ(sol.q[1], sol.q[2]);
  EXPECT_GT(sol.q[1], sol.q[0]);
  EXPECT_EQ(sol.recommendation, 1);
}

// ---- brute force: expectimax over the tree of histories (sequences of success outcomes) ----------------

struct BruteProblem {
  const Scenario* sc;
  std::vector<double> threats;
  TrustParams theta;
  int s0, f0;
  Weights wr, wm;
  BM model;
  double kappa, gamma;
};

// Q_a at the history `outcomes` (one 0/1 per look-ahead stage so far); trust from the explicit sums of
// model.md §3: α = α0 + Σ p_j·v_s, β = β0 + Σ (1 − p_j)·v_f.
std::vector<double> brute_q(const BruteProblem& p, std::vector<int>& outcomes);
double brute_v(const BruteProblem& p, std::vector<int>& outcomes) {
  if (outcomes.size() == p.threats.size()) return 0.0;
  double best = -HUGE_VAL;
  for (double q : brute_q(p, outcomes)) best = std::max(best, q);
  return best;
}
std::vector<double> brute_q(const BruteProblem& p, std::vector<int>& outcomes) {
  const std::size_t t = outcomes.size();
  double alpha = p.theta.alpha0 + p.theta.v_s * p.s0, beta = p.theta.beta0 + p.theta.v_f * p.f0;
  for (int o : outcomes) (o ? alpha += p.theta.v_s : beta += p.theta.v_f);
  const double tau = alpha / (alpha + beta);
  const double d = p.threats[t];
  const auto er_model = ref_expected(*p.sc, p.wm, d), er_robot = ref_expected(*p.sc, p.wr, d);
  const auto pi = ref_pi(*p.sc, p.wm, d);
  std::vector<double> q(p.sc->num_actions());
  for (int a = 0; a < p.sc->num_actions(); ++a) {
    const auto ph = ref_action_probs(p.model, er_model, p.kappa, a, tau);
    double rho = 0.0;  // the robot's reward averaged over the human's action and D
    for (int b = 0; b < p.sc->num_actions(); ++b) rho += ph[b] * er_robot[b];
    outcomes.push_back(1);
    const double v_success = brute_v(p, outcomes);
    outcomes.back() = 0;
    const double v_failure = brute_v(p, outcomes);
    outcomes.pop_back();
    q[a] = rho + p.gamma * (pi[a] * v_success + (1 - pi[a]) * v_failure);
  }
  return q;
}

void check_against_brute_force(const Scenario& sc, std::uint64_t seed, int horizon) {
  Rng rng(seed);
  BruteProblem p{&sc, {}, {}, 0, 0, {}, {}, BM::bounded_rationality_disuse, 0, 0};
  for (int t = 0; t < horizon; ++t) p.threats.push_back(rng.uniform());
  p.theta = {1 + 99 * rng.uniform(), 1 + 99 * rng.uniform(), 0.1 + 50 * rng.uniform(), 0.1 + 50 * rng.uniform()};
  p.s0 = static_cast<int>(rng.below(6));
  p.f0 = static_cast<int>(rng.below(6));
  p.wr = test::random_simplex(rng, sc.num_objectives());
  p.wm = rng.bernoulli(0.2) ? p.wr : test::random_simplex(rng, sc.num_objectives());
  const BM models[3] = {BM::bounded_rationality_disuse, BM::reverse_psychology, BM::disuse};
  p.model = models[rng.below(3)];
  p.kappa = 2.0 * rng.uniform();
  p.gamma = rng.uniform();

  SCOPED_TRACE("seed " + std::to_string(seed) + ", horizon " + std::to_string(horizon) + ", model " +
               std::string(to_string(p.model)));
  MdpSolver solver(sc);
  const MdpSolution sol = solver.solve({p.threats, p.theta, p.s0, p.f0, p.wr, p.wm, p.model, p.kappa, p.gamma});
  std::vector<int> history;
  const auto q = brute_q(p, history);
  ASSERT_EQ(sol.q.size(), q.size());
  int best = 0;
  for (std::size_t a = 0; a < q.size(); ++a) {
    EXPECT_NEAR(sol.q[a], q[a], 1e-9 * (1 + std::abs(q[a]))) << "action " << a;
    if (q[a] > q[best]) best = static_cast<int>(a);
  }
  bool near_tie = false;
  for (std::size_t a = 0; a < q.size(); ++a)
    if (static_cast<int>(a) != best && std::abs(q[a] - q[best]) < 1e-9) near_tie = true;
  if (!near_tie) {
    EXPECT_EQ(sol.recommendation, best);
  }
  const double alpha = p.theta.alpha0 + p.theta.v_s * p.s0, beta = p.theta.beta0 + p.theta.v_f * p.f0;
  EXPECT_NEAR(sol.trust, alpha / (alpha + beta), 1e-14);
}

TEST(Mdp, BackwardInductionEqualsBruteForceTwoActions) {
  const Scenario sc = search_and_threat();
  for (int horizon = 1; horizon <= 6; ++horizon)
    for (std::uint64_t seed = 1; seed <= 25; ++seed) check_against_brute_force(sc, 1000 * horizon + seed, horizon);
}

TEST(Mdp, BackwardInductionEqualsBruteForceThreeActions) {
  const Scenario sc = test::three_by_three();
  for (int horizon = 1; horizon <= 6; ++horizon)
    for (std::uint64_t seed = 1; seed <= 12; ++seed) check_against_brute_force(sc, 7000 * horizon + seed, horizon);
}

TEST(Mdp, BruteForceAlsoWithTheSearchThreatCostsChanged) {
  SearchThreatCosts costs;
  costs.health_cost = 3.0;
  costs.time_cost = 17.0;
  const Scenario sc = search_and_threat(costs);
  for (std::uint64_t seed = 1; seed <= 10; ++seed) check_against_brute_force(sc, 99000 + seed, 5);
}

TEST(Mdp, SolverIsReusableAndLongHorizonsAreFinite) {
  const Scenario sc = search_and_threat();
  MdpSolver solver(sc);
  std::vector<double> threats(40, 0.575);
  threats[0] = 0.1;
  const Weights w{0.8, 0.2};
  const MdpSolution a = solver.solve({threats, {60, 30, 15, 35}, 0, 0, w, w, BM::bounded_rationality_disuse, 0.2, 0.9});
  const std::vector<double> short_threats{0.9, 0.2};
  (void)solver.solve({short_threats, {1, 1, 1, 1}, 3, 1, w, w, BM::disuse, 0.2, 0.5});
  const MdpSolution b = solver.solve({threats, {60, 30, 15, 35}, 0, 0, w, w, BM::bounded_rationality_disuse, 0.2, 0.9});
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.recommendation, b.recommendation);
  for (double q : a.q) EXPECT_TRUE(std::isfinite(q));
  // Every value is a discounted sum of non-positive rewards bounded by the largest cost (10):
  for (double q : a.q) {
    EXPECT_LE(q, 0.0);
    EXPECT_GE(q, -10.0 / (1 - 0.9));
  }
}

}  // namespace
}  // namespace tava

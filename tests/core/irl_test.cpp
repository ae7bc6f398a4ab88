// Bayesian IRL over the human's weights on a grid over the simplex (model.md §6).
#include "tava/core/irl.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "reference.hpp"

namespace tava {
namespace {

using BM = BehaviourModel;

std::shared_ptr<const WeightGrid> grid(int m, double step) {
  return std::make_shared<const WeightGrid>(m, step);
}

double sum(std::span<const double> p) {
  return std::accumulate(p.begin(), p.end(), 0.0);
}

TEST(WeightGrid, TwoObjectivesDefaultStep) {
  const WeightGrid g(2, 0.05);
  ASSERT_EQ(g.size(), 21u);
  EXPECT_EQ(g.num_objectives(), 2);
  EXPECT_EQ(g.step(), 0.05);
  for (std::size_t i = 0; i < g.size(); ++i) {
    EXPECT_NEAR(g.point(i)[0], 0.05 * static_cast<double>(i), 1e-12);  // w_h ∈ {0, 0.05, …, 1} ascending
    EXPECT_NEAR(g.point(i)[0] + g.point(i)[1], 1.0, 1e-12);
  }
  EXPECT_EQ(g.point(0)[0], 0.0);
  EXPECT_EQ(g.point(20)[0], 1.0);
  EXPECT_EQ(g.find(Weights{0.35, 0.65}), 7u);
  EXPECT_EQ(g.find(Weights{0.36, 0.64}), g.size());
}

TEST(WeightGrid, ThreeObjectiveSimplexSizeAndOrder) {
  // Step 0.5: compositions of 2 into 3 parts, first coordinate outermost and ascending.
  const WeightGrid g(3, 0.5);
  const std::vector<std::vector<double>> expected{{0, 0, 1},     {0, 0.5, 0.5}, {0, 1, 0},
                                                  {0.5, 0, 0.5}, {0.5, 0.5, 0}, {1, 0, 0}};
  ASSERT_EQ(g.size(), expected.size());
  for (std::size_t i = 0; i < g.size(); ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(g.point(i)[j], expected[i][j], 1e-15) << "point " << i;
  // Size C(k + m − 1, m − 1): step 0.25 → C(6, 2) = 15; step 0.05 → C(22, 2) = 231; m = 4, step 0.25 → C(7, 3) = 35.
  EXPECT_EQ(WeightGrid(3, 0.25).size(), 15u);
  EXPECT_EQ(WeightGrid(3, 0.05).size(), 231u);
  EXPECT_EQ(WeightGrid(4, 0.25).size(), 35u);
  EXPECT_EQ(WeightGrid(1, 0.5).size(), 1u);
  const WeightGrid fine(3, 0.05);
  for (std::size_t i = 0; i < fine.size(); ++i) {
    EXPECT_NEAR(fine.point(i)[0] + fine.point(i)[1] + fine.point(i)[2], 1.0, 1e-12);
    if (i > 0) {  // lexicographic ascending order
      const auto a = fine.point(i - 1), b = fine.point(i);
      EXPECT_TRUE(a[0] < b[0] || (a[0] == b[0] && a[1] < b[1])) << "point " << i;
    }
  }
}

TEST(WeightGrid, Errors) {
  EXPECT_INVALID_INPUT(WeightGrid(2, 0.3), "step", "0.3", "divide");
  EXPECT_INVALID_INPUT(WeightGrid(2, 0.0), "step", "0");
  EXPECT_INVALID_INPUT(WeightGrid(2, 1.5), "step", "1.5");
  EXPECT_INVALID_INPUT(WeightGrid(0, 0.5), "objective");
}

TEST(WeightBelief, Priors) {
  const auto g = grid(2, 0.25);
  const WeightBelief u = WeightBelief::uniform(g);
  for (double p : u.probabilities()) EXPECT_NEAR(p, 0.2, 1e-15);
  EXPECT_NEAR(u.mean()[0], 0.5, 1e-15);
  EXPECT_NEAR(u.mean()[1], 0.5, 1e-15);
  // from_values normalises: (1, 2, 1, 0, 0) / 4
  const WeightBelief v = WeightBelief::from_values(g, {1, 2, 1, 0, 0});
  EXPECT_NEAR(v.probabilities()[1], 0.5, 1e-15);
  EXPECT_NEAR(v.mean()[0], 0.25 * 0.5 + 0.5 * 0.25, 1e-15);  // 0.25
  EXPECT_INVALID_INPUT(WeightBelief::from_values(g, {1, 2, 1}), "3", "5");
  EXPECT_INVALID_INPUT(WeightBelief::from_values(g, {1, -2, 1, 0, 0}), "-2");
  EXPECT_INVALID_INPUT(WeightBelief::from_values(g, {1, std::nan(""), 1, 0, 0}), "nan");
  EXPECT_INVALID_INPUT(WeightBelief::from_values(g, {0, 0, 0, 0, 0}), "sum");
}

TEST(WeightBelief, DirichletByHand) {
  // Dirichlet(3, 2) on the 0.25 grid: density ∝ w_h²·w_t at w_h = 0, ¼, ½, ¾, 1:
  //   0, 0.046875, 0.125, 0.140625, 0 (sum 0.3125) → (0, 0.15, 0.4, 0.45, 0); mean 0.0375 + 0.2 + 0.3375 = 0.575
  const double c[2] = {3, 2};
  const WeightBelief b = WeightBelief::dirichlet(grid(2, 0.25), c);
  const double expected[5] = {0, 0.15, 0.4, 0.45, 0};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(b.probabilities()[i], expected[i], 1e-12);
  EXPECT_NEAR(b.mean()[0], 0.575, 1e-12);
  // Concentration (1, 1) is the uniform prior (the simplex's edges keep their mass).
  const double flat[2] = {1, 1};
  const WeightBelief f = WeightBelief::dirichlet(grid(2, 0.25), flat);
  for (double p : f.probabilities()) EXPECT_NEAR(p, 0.2, 1e-12);
  // Symmetric 3-objective Dirichlet: the mean is the centre.
  const double sym[3] = {2, 2, 2};
  const WeightBelief s = WeightBelief::dirichlet(grid(3, 0.05), sym);
  for (double m : s.mean()) EXPECT_NEAR(m, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(sum(s.probabilities()), 1.0, 1e-12);
  // The default informed prior: a discretised Beta(8.06, 1.94) whose continuous mean is 0.806; on the
  // 0.05 grid its mean is 0.8025 (model.md: "mean health weight about 0.806").
  const WeightBelief informed = WeightBelief::dirichlet(grid(2, 0.05), kInformedPriorConcentration);
  EXPECT_NEAR(kInformedPriorConcentration[0] / (kInformedPriorConcentration[0] + kInformedPriorConcentration[1]), 0.806,
              1e-12);
  EXPECT_NEAR(informed.mean()[0], 0.8025, 5e-4);
  EXPECT_NEAR(informed.mean()[0], 0.806, 5e-3);
}

TEST(WeightBelief, DirichletErrors) {
  const double small[2] = {0.5, 2};
  EXPECT_INVALID_INPUT(WeightBelief::dirichlet(grid(2, 0.25), small), "concentration", "0.5", "[1, ");
  const double three[3] = {2, 2, 2};
  EXPECT_INVALID_INPUT(WeightBelief::dirichlet(grid(2, 0.25), three), "concentration", "2", "3");
}

TEST(WeightBelief, OneObservationDisuseByHand) {
  // Grid step 0.25, after-scan s = 0.5: E R(0) = −5·w_h, E R(1) = −10·(1 − w_h); the myopic best is 0 for
  // w_h ∈ {0, ¼, ½} and 1 for w_h ∈ {¾, 1}.
  const Scenario sc = search_and_threat();
  // Recommend 0, the human chooses 1, trust 0.4: P = 0.6·[best = 1] → all mass on {¾, 1}, half each.
  WeightBelief b = WeightBelief::uniform(grid(2, 0.25));
  ASSERT_TRUE(b.update(sc, BM::disuse, 0.2, 0, 1, 0.4, 0.5));
  const double after1[5] = {0, 0, 0, 0.5, 0.5};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(b.probabilities()[i], after1[i], 1e-12);
  EXPECT_NEAR(b.mean()[0], 0.875, 1e-12);
  // Recommend 0, the human follows: P = 0.4 + 0.6·[best = 0] = (1, 1, 1, 0.4, 0.4), normalised by 3.8.
  WeightBelief c = WeightBelief::uniform(grid(2, 0.25));
  ASSERT_TRUE(c.update(sc, BM::disuse, 0.2, 0, 0, 0.4, 0.5));
  const double after2[5] = {1 / 3.8, 1 / 3.8, 1 / 3.8, 0.4 / 3.8, 0.4 / 3.8};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(c.probabilities()[i], after2[i], 1e-12);
  EXPECT_NEAR(c.mean()[0], 1.45 / 3.8, 1e-12);
}

TEST(WeightBelief, OneObservationBoundedRationalityByHand) {
  // Grid {0, ½, 1}, s = 0.5, κ = 0.2, recommend 1, the human uses the robot (1), trust 0.5.
  // q_1(w) = 1 / (1 + exp(κ·(E R(0) − E R(1)))):  w_h = 0: E R = (0, −10) → 1/(1 + e^2)
  //   w_h = ½: (−2.5, −5) → 1/(1 + e^{0.5});   w_h = 1: (−5, 0) → 1/(1 + e^{−1})
  // likelihood L = 0.5 + 0.5·q_1; the posterior is L normalised (uniform prior).
  const Scenario sc = search_and_threat();
  WeightBelief b = WeightBelief::uniform(grid(2, 0.5));
  ASSERT_TRUE(b.update(sc, BM::bounded_rationality_disuse, 0.2, 1, 1, 0.5, 0.5));
  const double L[3] = {0.5 + 0.5 / (1 + std::exp(2.0)), 0.5 + 0.5 / (1 + std::exp(0.5)),
                       0.5 + 0.5 / (1 + std::exp(-1.0))};
  const double z = L[0] + L[1] + L[2];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(b.probabilities()[i], L[i] / z, 1e-12);
  EXPECT_NEAR(b.mean()[0], (0.5 * L[1] + L[2]) / z, 1e-12);
  // Numbers for the eye: L = (0.5596, 0.6888, 0.8655)
  EXPECT_NEAR(L[0], 0.5596, 1e-4);
  EXPECT_NEAR(L[1], 0.6888, 1e-4);
  EXPECT_NEAR(L[2], 0.8655, 1e-4);
  // A second observation multiplies in: the human ignores a recommendation to go alone (rec 0, act 1).
  WeightBelief c = b;
  ASSERT_TRUE(c.update(sc, BM::bounded_rationality_disuse, 0.2, 0, 1, 0.5, 0.5));
  const double L2[3] = {0.5 / (1 + std::exp(2.0)), 0.5 / (1 + std::exp(0.5)), 0.5 / (1 + std::exp(-1.0))};
  const double z2 = L[0] * L2[0] + L[1] * L2[1] + L[2] * L2[2];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(c.probabilities()[i], L[i] * L2[i] / z2, 1e-12);
}

TEST(WeightBelief, ImpossibleObservationLeavesTheBeliefUnchanged) {
  const Scenario sc = search_and_threat();
  // Trust 1: the human always follows, so not following is impossible under every weight.
  for (BM model : {BM::bounded_rationality_disuse, BM::reverse_psychology, BM::disuse}) {
    WeightBelief b = WeightBelief::dirichlet(grid(2, 0.05), kInformedPriorConcentration);
    const std::vector<double> before(b.probabilities().begin(), b.probabilities().end());
    EXPECT_FALSE(b.update(sc, model, 0.2, 0, 1, 1.0, 0.5)) << to_string(model);
    EXPECT_EQ(std::vector<double>(b.probabilities().begin(), b.probabilities().end()), before);
  }
  // Disuse: with the belief on w_h ≤ ½ (myopic best 0 at s = 0.5), choosing 1 against a recommendation
  // of 0 is impossible even with trust 0.4.
  WeightBelief b = WeightBelief::from_values(grid(2, 0.25), {1, 1, 1, 0, 0});
  const std::vector<double> before(b.probabilities().begin(), b.probabilities().end());
  EXPECT_FALSE(b.update(sc, BM::disuse, 0.2, 0, 1, 0.4, 0.5));
  EXPECT_EQ(std::vector<double>(b.probabilities().begin(), b.probabilities().end()), before);
  // ... and still updates fine afterwards.
  EXPECT_TRUE(b.update(sc, BM::disuse, 0.2, 0, 0, 0.4, 0.5));
  EXPECT_NEAR(sum(b.probabilities()), 1.0, 1e-12);
}

// Many random updates: the belief stays a distribution and equals prior·Π likelihoods (normalised once).
void random_updates(const Scenario& sc, double step, std::uint64_t seed) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  Rng rng(seed);
  const auto g = grid(sc.num_objectives(), step);
  WeightBelief b = WeightBelief::uniform(g);
  std::vector<double> log_ref(g->size(), 0.0);
  for (int i = 0; i < 200; ++i) {
    const int rec = static_cast<int>(rng.below(static_cast<std::uint64_t>(sc.num_actions())));
    const int act = static_cast<int>(rng.below(static_cast<std::uint64_t>(sc.num_actions())));
    const double trust = 0.01 + 0.98 * rng.uniform(), s = rng.uniform(), kappa = 0.5 * rng.uniform();
    ASSERT_TRUE(b.update(sc, BM::bounded_rationality_disuse, kappa, rec, act, trust, s));
    double total = 0.0;
    for (double p : b.probabilities()) {
      ASSERT_GE(p, 0.0);
      ASSERT_TRUE(std::isfinite(p));
      total += p;
    }
    ASSERT_NEAR(total, 1.0, 1e-12) << "update " << i;
    for (std::size_t k = 0; k < g->size(); ++k) {
      const std::vector<double> w(g->point(k).begin(), g->point(k).end());
      log_ref[k] += std::log(
          test::ref_action_probs(BM::bounded_rationality_disuse, test::ref_expected(sc, w, s), kappa, rec, trust)[act]);
    }
  }
  const double top = *std::max_element(log_ref.begin(), log_ref.end());
  double z = 0.0;
  for (double l : log_ref) z += std::exp(l - top);
  for (std::size_t k = 0; k < g->size(); ++k)
    EXPECT_NEAR(b.probabilities()[k], std::exp(log_ref[k] - top) / z, 1e-9) << "grid point " << k;
  double mean_sum = 0.0;
  for (double m : b.mean()) mean_sum += m;
  EXPECT_NEAR(mean_sum, 1.0, 1e-12);
}

TEST(WeightBelief, StaysNormalisedOverManyRandomUpdates) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) random_updates(search_and_threat(), 0.05, seed);
  for (std::uint64_t seed = 1; seed <= 2; ++seed) random_updates(test::three_by_three(), 0.1, 100 + seed);
}

TEST(WeightBelief, ReversePsychologyCarriesNoInformation) {
  // P(a^h | a^r, t) does not depend on w under reverse psychology: the belief does not move.
  const Scenario sc = search_and_threat();
  WeightBelief b = WeightBelief::dirichlet(grid(2, 0.05), kInformedPriorConcentration);
  const Weights before = b.mean();
  ASSERT_TRUE(b.update(sc, BM::reverse_psychology, 0.2, 1, 0, 0.3, 0.9));
  EXPECT_NEAR(b.mean()[0], before[0], 1e-12);
}

}  // namespace
}  // namespace tava

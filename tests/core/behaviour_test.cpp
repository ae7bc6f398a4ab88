// Human trust-behaviour models (model.md §4): bounded-rationality disuse, reverse psychology, disuse.
#include "tava/core/behaviour.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "reference.hpp"

namespace tava {
namespace {

using BM = BehaviourModel;

std::vector<double> probs(BM model, std::vector<double> er, double kappa, int rec, double t) {
  std::vector<double> out(er.size());
  action_probabilities(model, er, kappa, rec, t, out);
  return out;
}

TEST(Behaviour, BoundedRationalityByHand) {
  // w = (0.8, 0.2), d = 0.3: E R = (−2.4, −2). κ = 0.2:
  // q_0 = e^{−0.48} / (e^{−0.48} + e^{−0.4}) = 1 / (1 + e^{0.08}) = 0.4800106...
  const double q0 = 1.0 / (1.0 + std::exp(0.08));
  EXPECT_NEAR(q0, 0.48001066, 1e-8);
  // trust 0.6, recommend 0: P(0) = 0.6 + 0.4·q_0, P(1) = 0.4·(1 − q_0)
  auto p = probs(BM::bounded_rationality_disuse, {-2.4, -2.0}, 0.2, 0, 0.6);
  EXPECT_NEAR(p[0], 0.6 + 0.4 * q0, 1e-12);
  EXPECT_NEAR(p[1], 0.4 * (1 - q0), 1e-12);
  EXPECT_NEAR(p[0], 0.79200426, 1e-8);
  // recommend 1: P(1) = 0.6 + 0.4·(1 − q_0), P(0) = 0.4·q_0
  p = probs(BM::bounded_rationality_disuse, {-2.4, -2.0}, 0.2, 1, 0.6);
  EXPECT_NEAR(p[1], 0.6 + 0.4 * (1 - q0), 1e-12);
  EXPECT_NEAR(p[0], 0.4 * q0, 1e-12);
  // κ = 0: q uniform, so trust 0.6 and recommend 1 give (0.2, 0.8)
  p = probs(BM::bounded_rationality_disuse, {-2.4, -2.0}, 0.0, 1, 0.6);
  EXPECT_NEAR(p[0], 0.2, 1e-12);
  EXPECT_NEAR(p[1], 0.8, 1e-12);
  // trust 1: always follows; trust 0: pure softmax
  p = probs(BM::bounded_rationality_disuse, {-2.4, -2.0}, 0.2, 0, 1.0);
  EXPECT_NEAR(p[0], 1.0, 1e-12);
  p = probs(BM::bounded_rationality_disuse, {-2.4, -2.0}, 0.2, 1, 0.0);
  EXPECT_NEAR(p[0], q0, 1e-12);
}

TEST(Behaviour, BoundedRationalityThreeActions) {
  // E R = (−2.6, −3.1, −3.4), κ = 1: q ∝ (1, e^{−0.5}, e^{−0.8})
  const double z = 1 + std::exp(-0.5) + std::exp(-0.8);
  const double q[3] = {1 / z, std::exp(-0.5) / z, std::exp(-0.8) / z};
  auto p = probs(BM::bounded_rationality_disuse, {-2.6, -3.1, -3.4}, 1.0, 2, 0.3);
  EXPECT_NEAR(p[0], 0.7 * q[0], 1e-12);
  EXPECT_NEAR(p[1], 0.7 * q[1], 1e-12);
  EXPECT_NEAR(p[2], 0.3 + 0.7 * q[2], 1e-12);
  std::vector<double> u(3);
  not_following_distribution(BM::bounded_rationality_disuse, std::vector<double>{-2.6, -3.1, -3.4}, 1.0, 2, u);
  EXPECT_NEAR(u[0], q[0], 1e-12);
  EXPECT_NEAR(u[2], q[2], 1e-12);
}

TEST(Behaviour, ReversePsychologyByHand) {
  // P(follow) = t; otherwise the opposite of the recommendation.
  auto p = probs(BM::reverse_psychology, {-2.4, -2.0}, 0.2, 0, 0.7);
  EXPECT_NEAR(p[0], 0.7, 1e-12);
  EXPECT_NEAR(p[1], 0.3, 1e-12);
  p = probs(BM::reverse_psychology, {-2.4, -2.0}, 0.2, 1, 0.7);
  EXPECT_NEAR(p[0], 0.3, 1e-12);
  EXPECT_NEAR(p[1], 0.7, 1e-12);
  // Rewards and κ do not matter.
  p = probs(BM::reverse_psychology, {-100.0, 0.0}, 5.0, 1, 0.25);
  EXPECT_NEAR(p[0], 0.75, 1e-12);
  // n = 3 (the library's reading of "the opposite": uniform over the others): t = 0.4, recommend 1
  p = probs(BM::reverse_psychology, {-2.6, -3.1, -3.4}, 1.0, 1, 0.4);
  EXPECT_NEAR(p[0], 0.3, 1e-12);
  EXPECT_NEAR(p[1], 0.4, 1e-12);
  EXPECT_NEAR(p[2], 0.3, 1e-12);
}

TEST(Behaviour, DisuseByHand) {
  // E R = (−2.4, −2): myopically best is 1.
  auto p = probs(BM::disuse, {-2.4, -2.0}, 0.2, 0, 0.6);
  EXPECT_NEAR(p[0], 0.6, 1e-12);
  EXPECT_NEAR(p[1], 0.4, 1e-12);
  p = probs(BM::disuse, {-2.4, -2.0}, 0.2, 1, 0.6);
  EXPECT_NEAR(p[0], 0.0, 1e-12);
  EXPECT_NEAR(p[1], 1.0, 1e-12);
  // A tie: the not-following mass is split evenly. t = 0.5, recommend 0: (0.5 + 0.25, 0.25)
  p = probs(BM::disuse, {-5.0, -5.0}, 0.2, 0, 0.5);
  EXPECT_NEAR(p[0], 0.75, 1e-12);
  EXPECT_NEAR(p[1], 0.25, 1e-12);
  // three actions, best is 0: recommend 2, t = 0.3 → (0.7, 0, 0.3)
  p = probs(BM::disuse, {-2.6, -3.1, -3.4}, 1.0, 2, 0.3);
  EXPECT_NEAR(p[0], 0.7, 1e-12);
  EXPECT_NEAR(p[1], 0.0, 1e-12);
  EXPECT_NEAR(p[2], 0.3, 1e-12);
}

TEST(Behaviour, ProbabilitiesSumToOneAndMatchReference) {
  Rng rng(2024);
  for (BM model : {BM::bounded_rationality_disuse, BM::reverse_psychology, BM::disuse}) {
    for (int trial = 0; trial < 300; ++trial) {
      const int n = 2 + static_cast<int>(rng.below(4));
      std::vector<double> er(n);
      for (double& e : er) e = -20.0 * rng.uniform();
      const double kappa = trial % 10 == 0 ? 1e6 : 3.0 * rng.uniform();  // also a huge κ: no overflow
      const int rec = static_cast<int>(rng.below(static_cast<std::uint64_t>(n)));
      const double t = trial % 7 == 0 ? (trial % 2 ? 0.0 : 1.0) : rng.uniform();
      const auto p = probs(model, er, kappa, rec, t);
      double sum = 0.0;
      for (double x : p) {
        EXPECT_TRUE(std::isfinite(x));
        EXPECT_GE(x, 0.0);
        EXPECT_LE(x, 1.0 + 1e-12);
        sum += x;
      }
      EXPECT_NEAR(sum, 1.0, 1e-12) << to_string(model) << " trial " << trial;
      EXPECT_GE(p[rec], t - 1e-12);  // following has probability at least t
      if (kappa < 100) {
        const auto ref = test::ref_action_probs(model, er, kappa, rec, t);
        for (int b = 0; b < n; ++b) EXPECT_NEAR(p[b], ref[b], 1e-12) << to_string(model) << " trial " << trial;
      }
    }
  }
}

TEST(Behaviour, Names) {
  for (BM model : {BM::bounded_rationality_disuse, BM::reverse_psychology, BM::disuse}) {
    EXPECT_EQ(behaviour_model_from_string(to_string(model)), model);
  }
  EXPECT_EQ(to_string(BM::bounded_rationality_disuse), "brd");
  EXPECT_EQ(behaviour_model_from_string("bounded-rationality-disuse"), BM::bounded_rationality_disuse);
  EXPECT_FALSE(behaviour_model_from_string("BRD").has_value());
}

}  // namespace
}  // namespace tava

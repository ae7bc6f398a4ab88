// Beta trust dynamics (model.md §3): α_i = α0 + v_s·S_i, β_i = β0 + v_f·F_i, trust = the Beta mean.
#include "tava/core/trust.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "reference.hpp"

namespace tava {
namespace {

TEST(TrustDynamics, ShapesAndMeansByHand) {
  // θ = (2, 3, 1.5, 0.5), S = 2, F = 4: α = 2 + 1.5·2 = 5, β = 3 + 0.5·4 = 5, mean 1/2
  BetaShape s = trust_distribution({2, 3, 1.5, 0.5}, 2, 4);
  EXPECT_DOUBLE_EQ(s.alpha, 5.0);
  EXPECT_DOUBLE_EQ(s.beta, 5.0);
  EXPECT_DOUBLE_EQ(s.mean(), 0.5);
  // θ = (60, 30, 15, 35) before any interaction: 60 / 90 = 2/3
  EXPECT_NEAR(expected_trust({60, 30, 15, 35}, 0, 0), 2.0 / 3.0, 1e-15);
  // after 3 successes and 1 failure: α = 60 + 45 = 105, β = 30 + 35 = 65, mean 105/170
  s = trust_distribution({60, 30, 15, 35}, 3, 1);
  EXPECT_DOUBLE_EQ(s.alpha, 105.0);
  EXPECT_DOUBLE_EQ(s.beta, 65.0);
  EXPECT_NEAR(expected_trust({60, 30, 15, 35}, 3, 1), 105.0 / 170.0, 1e-15);
}

TEST(TrustDynamics, SuccessesRaiseAndFailuresLowerTrust) {
  const TrustParams theta{10, 10, 4, 6};
  for (int s = 0; s < 10; ++s) {
    for (int f = 0; f < 10; ++f) {
      EXPECT_GT(expected_trust(theta, s + 1, f), expected_trust(theta, s, f));
      EXPECT_LT(expected_trust(theta, s, f + 1), expected_trust(theta, s, f));
      const BetaShape b = trust_distribution(theta, s, f);
      EXPECT_NEAR(b.mean(), (10.0 + 4.0 * s) / (20.0 + 4.0 * s + 6.0 * f), 1e-15);
    }
  }
}

TEST(TrustPrior, LogDensityByHand) {
  TrustPrior prior;
  prior.shape = {3, 1, 2, 1};
  prior.rate = {0.5, 0.0, 1.0, 2.0};
  // Σ (shape_k − 1)·ln x_k − rate_k·x_k at θ = (4, 7, 2, 1): 2 ln 4 − 2 + 0 − 0 + ln 2 − 2 + 0 − 2
  const double expected = 2 * std::log(4.0) - 2.0 + std::log(2.0) - 2.0 - 2.0;
  EXPECT_NEAR(prior.log_density({4, 7, 2, 1}), expected, 1e-12);
}

TEST(TrustPrior, PopulationMethodOfMoments) {
  // α0 values 10 and 30: mean 20, sample variance 200 → shape 400/200 = 2, rate 2/20 = 0.1.
  // β0 values 5 and 5: variance 0 → shape 1, rate 1/5.
  // v_s 300 is clamped to the bound 200: values 100, 200 → mean 150, variance 5000, shape 4.5, rate 0.03.
  // v_f values 1 and 100: mean 50.5, variance 4900.5, m²/v = 0.52 → floored to 1, rate 1/50.5.
  const std::vector<TrustParams> population{{10, 5, 100, 1}, {30, 5, 300, 100}};
  const TrustPrior prior = fit_population_prior(population, TrustBounds{});
  EXPECT_NEAR(prior.shape[0], 2.0, 1e-12);
  EXPECT_NEAR(prior.rate[0], 0.1, 1e-12);
  EXPECT_NEAR(prior.shape[1], 1.0, 1e-12);
  EXPECT_NEAR(prior.rate[1], 0.2, 1e-12);
  EXPECT_NEAR(prior.shape[2], 4.5, 1e-12);
  EXPECT_NEAR(prior.rate[2], 0.03, 1e-12);
  EXPECT_NEAR(prior.shape[3], 1.0, 1e-12);
  EXPECT_NEAR(prior.rate[3], 1.0 / 50.5, 1e-12);
  EXPECT_INVALID_INPUT(fit_population_prior(std::vector<TrustParams>{{10, 5, 1, 1}}, TrustBounds{}), "2");
}

TEST(TrustEstimation, Names) {
  EXPECT_EQ(to_string(TrustEstimation::maximum_likelihood), "mle");
  EXPECT_EQ(to_string(TrustEstimation::maximum_a_posteriori), "map");
}

}  // namespace
}  // namespace tava

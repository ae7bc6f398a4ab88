// Independent reference implementations for the tests, written straight from model.md (not from the
// library's sources), plus small helpers. Everything here is deliberately naive.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tava/core/behaviour.hpp"
#include "tava/core/error.hpp"
#include "tava/core/rng.hpp"
#include "tava/core/scenario.hpp"

namespace tava::test {

// R(D, a) = − Σ_k w_k · cost_k(D, a)   (model.md §2)
inline double ref_reward(const Scenario& sc, const std::vector<double>& w, int outcome, int action) {
  double r = 0.0;
  for (int k = 0; k < sc.num_objectives(); ++k) r -= w[k] * sc.objectives()[k].model_cost[outcome][action];
  return r;
}

// E R(a) = (1 − d)·R(0, a) + d·R(1, a)
inline std::vector<double> ref_expected(const Scenario& sc, const std::vector<double>& w, double d) {
  std::vector<double> out(sc.num_actions());
  for (int a = 0; a < sc.num_actions(); ++a) out[a] = (1 - d) * ref_reward(sc, w, 0, a) + d * ref_reward(sc, w, 1, a);
  return out;
}

// P(a^h = b | a^r = rec, t) per model.md §4. For reverse psychology with n > 2 actions, "the opposite" is
// read as uniform over the other actions (the library's documented choice); disuse ties are split evenly.
inline std::vector<double> ref_action_probs(BehaviourModel model, const std::vector<double>& er, double kappa, int rec,
                                            double t) {
  const auto n = er.size();
  std::vector<double> u(n, 0.0);
  if (model == BehaviourModel::bounded_rationality_disuse) {
    double z = 0.0;
    for (std::size_t b = 0; b < n; ++b) z += std::exp(kappa * er[b]);
    for (std::size_t b = 0; b < n; ++b) u[b] = std::exp(kappa * er[b]) / z;
  } else if (model == BehaviourModel::reverse_psychology) {
    for (std::size_t b = 0; b < n; ++b) u[b] = static_cast<int>(b) == rec ? 0.0 : 1.0 / static_cast<double>(n - 1);
  } else {
    double top = er[0];
    for (double e : er) top = std::max(top, e);
    int count = 0;
    for (double e : er) count += e == top;
    for (std::size_t b = 0; b < n; ++b) u[b] = er[b] == top ? 1.0 / count : 0.0;
  }
  std::vector<double> p(n);
  for (std::size_t b = 0; b < n; ++b) p[b] = (1 - t) * u[b] + (static_cast<int>(b) == rec ? t : 0.0);
  return p;
}

// π_a = Σ_D P(D)·[R(D, a) > R(D, b) for every b ≠ a]   (strict, model.md §5)
inline std::vector<double> ref_pi(const Scenario& sc, const std::vector<double>& w, double d) {
  const int n = sc.num_actions();
  std::vector<double> pi(n, 0.0);
  for (int D = 0; D < 2; ++D) {
    for (int a = 0; a < n; ++a) {
      bool strict = true;
      for (int b = 0; b < n; ++b)
        if (b != a && !(ref_reward(sc, w, D, a) > ref_reward(sc, w, D, b))) strict = false;
      if (strict) pi[a] += D == 1 ? d : 1 - d;
    }
  }
  return pi;
}

// A 3-objective, 3-action scenario for the "beyond the paper" tests (model.md §8): reach a site on foot,
// with a drone escort or with the armored robot; objectives health, time, energy.
inline Scenario three_by_three() {
  Objective health{"health", "points", 100.0, {{0, 0, 0}, {10, 4, 0}}, {{0, 0, 0}, {5, 2, 0}}};
  Objective time{"time", "s", 1500.0, {{0, 3, 10}, {0, 3, 10}}, {{20, 26, 35}, {20, 26, 35}}};
  Objective energy{"energy", "Wh", 500.0, {{0, 6, 2}, {1, 6, 2}}, {{0, 12, 4}, {2, 12, 4}}};
  return Scenario("three-by-three", {"walk", "drone", "robot"}, {health, time, energy});
}

// A random point of the m-simplex (normalised exponentials).
inline std::vector<double> random_simplex(Rng& rng, int m) {
  std::vector<double> w(m);
  double z = 0.0;
  for (double& x : w) z += x = -std::log(rng.uniform_open());
  for (double& x : w) x /= z;
  return w;
}

// Expects `statement` to throw tava::InvalidInput whose message contains every one of `fragments`.
#define EXPECT_INVALID_INPUT(statement, ...)                                    \
  do {                                                                          \
    try {                                                                       \
      statement;                                                                \
      ADD_FAILURE() << "expected InvalidInput from: " #statement;               \
    } catch (const ::tava::InvalidInput& e_) {                                  \
      for (const std::string& f_ : std::vector<std::string>{__VA_ARGS__})       \
        EXPECT_NE(std::string(e_.what()).find(f_), std::string::npos)           \
            << "message '" << e_.what() << "' does not contain '" << f_ << "'"; \
      EXPECT_EQ(e_.exit_code(), 2);                                             \
    }                                                                           \
  } while (false)

}  // namespace tava::test

// The trust-aware MDP over the remaining sites, solved by backward induction (model.md §5).
#pragma once

#include <span>
#include <vector>

#include "tava/core/behaviour.hpp"
#include "tava/core/scenario.hpp"
#include "tava/core/trust.hpp"

namespace tava {

struct MdpProblem {
  // Threat level per look-ahead stage: [s_i, d_{i+1}, …, d_{N−1}] (after-scan first, then priors); K = size ≥ 1.
  std::span<const double> threat_levels;
  TrustParams theta;  // current estimate
  int successes = 0;  // S_i, F_i so far: α_i = α0 + v_s·S_i, β_i = β0 + v_f·F_i
  int failures = 0;
  std::span<const double> robot_weights;  // w^r: the reward the MDP optimizes
  std::span<const double> model_weights;  // ŵ: the human's weights in the behaviour model and π_a
  BehaviourModel behaviour = BehaviourModel::bounded_rationality_disuse;
  double kappa = 0.2;  // rationality in the robot's model
  double gamma = 0.9;  // discount
};

struct MdpSolution {
  int recommendation = 0;  // argmax_a Q_a(0, 0); ties recommend the lowest index
  std::vector<double> q;   // Q_a(0, 0) per action
  double trust = 0.0;      // τ(0, 0) = α_i / (α_i + β_i)
};

// Reusable solver: keeps its work buffers between solves. Not thread-safe; use one
// per thread. Inputs are trusted (validated where they enter: Session, CLI).
class MdpSolver {
 public:
  explicit MdpSolver(const Scenario& scenario);
  MdpSolution solve(const MdpProblem& problem);

 private:
  const Scenario* scenario_;
  std::vector<double> value_, next_value_;
  std::vector<double> follow_reward_, fallback_reward_, success_prob_;  // per action, per stage
  std::vector<double> expected_model_, expected_robot_, fallback_;
  std::vector<double> q_;
};

// π_a at threat level d: Σ_D P(D)·[R^ŵ(D, a) > R^ŵ(D, b) for every b ≠ a] (strict; rewards within
// Scenario::reward_tolerance() are ties).
void success_probabilities(const Scenario& scenario, std::span<const double> model_weights, double threat_level,
                           std::span<double> out);
// p_j: 1 iff R^h(D, a^r) ≥ R^h(D, a) for every a (ties, within the tolerance, count as success), on the
// realized outcome D.
bool recommendation_succeeded(const Scenario& scenario, std::span<const double> weights, int outcome, int recommended);

}  // namespace tava

#include "tava/core/mdp.hpp"

#include <algorithm>

namespace tava {

void success_probabilities(const Scenario& scenario, std::span<const double> model_weights, double threat_level,
                           std::span<double> out) {
  const int n = scenario.num_actions();
  for (int a = 0; a < n; ++a) out[a] = 0.0;
  for (int outcome = 0; outcome < 2; ++outcome) {
    const double p = outcome == 1 ? threat_level : 1.0 - threat_level;
    for (int a = 0; a < n; ++a) {
      const double ra = scenario.reward(model_weights, outcome, a);
      bool best = true;
      for (int b = 0; b < n && best; ++b) {
        best = b == a || ra > scenario.reward(model_weights, outcome, b) + scenario.reward_tolerance();
      }
      if (best) out[a] += p;
    }
  }
}

bool recommendation_succeeded(const Scenario& scenario, std::span<const double> weights, int outcome, int recommended) {
  const double r = scenario.reward(weights, outcome, recommended) + scenario.reward_tolerance();
  for (int a = 0; a < scenario.num_actions(); ++a)
    if (scenario.reward(weights, outcome, a) > r) return false;
  return true;
}

MdpSolver::MdpSolver(const Scenario& scenario) : scenario_(&scenario) {
  const auto n = static_cast<std::size_t>(scenario.num_actions());
  expected_model_.resize(n);
  expected_robot_.resize(n);
  fallback_.resize(n);
  q_.resize(n);
}

MdpSolution MdpSolver::solve(const MdpProblem& p) {
  const Scenario& sc = *scenario_;
  const int n = sc.num_actions();
  const int K = static_cast<int>(p.threat_levels.size());
  follow_reward_.resize(static_cast<std::size_t>(K) * n);
  fallback_reward_.resize(static_cast<std::size_t>(K) * n);
  success_prob_.resize(static_cast<std::size_t>(K) * n);
  value_.assign(K + 1, 0.0);
  next_value_.assign(K + 1, 0.0);

  // Per stage and recommendation a: ρ_a(τ) = τ·E R^r(a) + (1 − τ)·Σ_b u_b(a)·E R^r(b), so two numbers per
  // (stage, a) and the trust τ(t, n) give the immediate reward at every state.
  for (int t = 0; t < K; ++t) {
    const double d = p.threat_levels[t];
    if (t > 0 && d == p.threat_levels[t - 1]) {  // the prior threat is often the same at every site
      std::copy_n(follow_reward_.begin() + (t - 1) * n, n, follow_reward_.begin() + t * n);
      std::copy_n(fallback_reward_.begin() + (t - 1) * n, n, fallback_reward_.begin() + t * n);
      std::copy_n(success_prob_.begin() + (t - 1) * n, n, success_prob_.begin() + t * n);
      continue;
    }
    sc.expected_rewards(p.model_weights, d, expected_model_);
    sc.expected_rewards(p.robot_weights, d, expected_robot_);
    success_probabilities(sc, p.model_weights, d, {success_prob_.data() + t * n, static_cast<std::size_t>(n)});
    for (int a = 0; a < n; ++a) {
      not_following_distribution(p.behaviour, expected_model_, p.kappa, a, fallback_);
      double fallback = 0.0;
      for (int b = 0; b < n; ++b) fallback += fallback_[b] * expected_robot_[b];
      follow_reward_[t * n + a] = expected_robot_[a];
      fallback_reward_[t * n + a] = fallback;
    }
  }

  const double alpha = p.theta.alpha0 + p.theta.v_s * p.successes;
  const double beta = p.theta.beta0 + p.theta.v_f * p.failures;
  // Backward induction over stages t = K−1 … 0, states n = 0 … t (successes within the look-ahead).
  for (int t = K - 1; t >= 0; --t) {
    const double* follow = follow_reward_.data() + t * n;
    const double* fallback = fallback_reward_.data() + t * n;
    const double* success = success_prob_.data() + t * n;
    for (int s = 0; s <= t; ++s) {
      const double a_t = alpha + s * p.theta.v_s;
      const double tau = a_t / (a_t + beta + (t - s) * p.theta.v_f);
      double best = 0.0;
      for (int a = 0; a < n; ++a) {
        const double q = tau * follow[a] + (1.0 - tau) * fallback[a] +
                         p.gamma * (success[a] * value_[s + 1] + (1.0 - success[a]) * value_[s]);
        if (t == 0) q_[a] = q;
        if (a == 0 || q > best) best = q;
      }
      next_value_[s] = best;
    }
    std::swap(value_, next_value_);
  }

  MdpSolution solution;
  solution.q.assign(q_.begin(), q_.end());
  for (int a = 1; a < n; ++a)
    if (q_[a] > q_[solution.recommendation]) solution.recommendation = a;
  solution.trust = alpha / (alpha + beta);
  return solution;
}

}  // namespace tava

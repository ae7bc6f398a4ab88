// Scenarios with m objectives and n actions (model.md §2, §8). The outcome of a site is binary: threat
// D = 1 or no threat D = 0, with P(D = 1) = the threat level d.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "tava/core/error.hpp"

namespace tava {

// Weights over the objectives: non-negative, summing to 1 (a point of the m-simplex).
using Weights = std::vector<double>;

struct Objective {
  std::string name;       // e.g. "health"
  std::string unit;       // world unit, e.g. "points", "s"
  double budget = 100.0;  // world budget for the performance score (model.md §7), > 0
  // Model cost (agent's internal units, model.md §2) and world cost (what the participant sees),
  // indexed [outcome D][action a], outcome 0 = no threat, 1 = threat.
  std::vector<std::vector<double>> model_cost;
  std::vector<std::vector<double>> world_cost;
  // A resource that runs out (health): what is spent never exceeds the budget, so the remainder
  // budget − spent is floored at 0 (model.md §7). Otherwise (time) the spent amount is not capped.
  bool floored = false;
};

class Scenario {
 public:
  // Throws InvalidInput unless there are >= 1 objectives, >= 2 actions and every table is 2 x n and finite.
  Scenario(std::string name, std::vector<std::string> actions, std::vector<Objective> objectives);

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] int num_objectives() const { return static_cast<int>(objectives_.size()); }
  [[nodiscard]] int num_actions() const { return static_cast<int>(actions_.size()); }
  [[nodiscard]] const std::vector<std::string>& actions() const { return actions_; }
  [[nodiscard]] const std::vector<Objective>& objectives() const { return objectives_; }
  [[nodiscard]] int objective_index(const std::string& name) const;  // -1 if absent

  [[nodiscard]] double model_cost(int objective, int outcome, int action) const {
    return cost_[(objective * 2 + outcome) * num_actions() + action];
  }

  // R^o(D, a) = − Σ_k w_k · cost_k(D, a)  (model.md §2, paper eq. 1).
  [[nodiscard]] double reward(std::span<const double> weights, int outcome, int action) const;

  // Rewards closer than this are equal (ties): weights computed as posterior means carry rounding error of
  // ~1e-16, which must not decide a comparison such as w_h·H = w_t·C at w = (0.5, 0.5).
  [[nodiscard]] double reward_tolerance() const { return tolerance_; }

  // E R(a) at threat level d, for every action: out[a] = (1 − d)·R(0, a) + d·R(1, a).
  void expected_rewards(std::span<const double> weights, double threat_level, std::span<double> out) const;

  // Throws InvalidInput naming `what` unless weights has m entries in [0, 1] summing to 1 (±1e-9).
  void validate_weights(const std::string& what, std::span<const double> weights) const;

  // The world after one more site: adds each objective's world cost of (outcome, action) to `spent` (m
  // entries), what a floored objective spends capped at its budget (model.md §7: health never below 0).
  void spend(std::span<double> spent, int outcome, int action) const;
  void validate_action(const std::string& what, int action) const;

 private:
  std::string name_;
  std::vector<std::string> actions_;
  std::vector<Objective> objectives_;
  std::vector<double> cost_;  // flattened model_cost, [(objective·2 + outcome)·n + action]
  double tolerance_ = 0.0;    // 1e-12 · Σ_k max |cost_k|
};

// The accepted ranges of SearchThreatCosts' model costs (the study file's [model] and the CLI's options).
namespace cost_range {
inline constexpr Range model_cost{0.0, 1e6};  // H and C
}  // namespace cost_range

struct SearchThreatCosts {
  double health_cost = 10.0;         // H, model units
  double time_cost = 10.0;           // C, model units
  double health_loss = 5.0;          // world: points lost to an unprotected threat
  double start_health = 100.0;       // world
  double search_time_s = 20.0;       // world: a plain search
  double deploy_time_s = 15.0;       // world: extra time for the armored robot
  double time_budget_s = 25.0 * 60;  // world: mission time budget (model.md §7)
};

// The paper's scenario: objectives {health, time}, actions {0 = go in alone, 1 = use the armored robot}.
Scenario search_and_threat(const SearchThreatCosts& costs = {});

}  // namespace tava

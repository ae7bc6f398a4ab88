#include "tava/core/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "tava/core/error.hpp"

namespace tava {

Scenario::Scenario(std::string name, std::vector<std::string> actions, std::vector<Objective> objectives)
    : name_(std::move(name)), actions_(std::move(actions)), objectives_(std::move(objectives)) {
  const int n = num_actions();
  if (n < 2) throw InvalidInput("scenario '" + name_ + "': needs at least 2 actions, has " + std::to_string(n));
  if (objectives_.empty()) throw InvalidInput("scenario '" + name_ + "': needs at least 1 objective");
  for (const auto& objective : objectives_) {
    const std::string where = "scenario '" + name_ + "', objective '" + objective.name + "'";
    if (!(objective.budget > 0.0) || !std::isfinite(objective.budget)) {
      throw InvalidInput(where + ": budget " + format_value(objective.budget) + " must be positive");
    }
    for (const auto* table : {&objective.model_cost, &objective.world_cost}) {
      const char* kind = table == &objective.model_cost ? "model cost" : "world cost";
      if (table->size() != 2) {
        throw InvalidInput(where + ": " + kind + " needs 2 rows (no threat, threat), has " +
                           std::to_string(table->size()));
      }
      for (const auto& row : *table) {
        if (static_cast<int>(row.size()) != n) {
          throw InvalidInput(where + ": " + kind + " rows need " + std::to_string(n) +
                             " entries (one per action), a row has " + std::to_string(row.size()));
        }
        for (double c : row) {
          if (!std::isfinite(c)) throw InvalidInput(where + ": " + kind + " " + format_value(c) + " is not finite");
        }
      }
    }
  }
  cost_.resize(objectives_.size() * 2 * n);
  for (int k = 0; k < num_objectives(); ++k)
    for (int d = 0; d < 2; ++d)
      for (int a = 0; a < n; ++a) cost_[(k * 2 + d) * n + a] = objectives_[k].model_cost[d][a];
  for (int k = 0; k < num_objectives(); ++k) {
    double largest = 0.0;
    for (const auto& row : objectives_[k].model_cost)
      for (double c : row) largest = std::max(largest, std::abs(c));
    tolerance_ += 1e-12 * largest;
  }
}

int Scenario::objective_index(const std::string& name) const {
  for (int k = 0; k < num_objectives(); ++k)
    if (objectives_[k].name == name) return k;
  return -1;
}

double Scenario::reward(std::span<const double> weights, int outcome, int action) const {
  double r = 0.0;
  for (int k = 0; k < num_objectives(); ++k) r -= weights[k] * model_cost(k, outcome, action);
  return r;
}

void Scenario::expected_rewards(std::span<const double> weights, double threat_level, std::span<double> out) const {
  for (int a = 0; a < num_actions(); ++a) {
    out[a] = (1.0 - threat_level) * reward(weights, 0, a) + threat_level * reward(weights, 1, a);
  }
}

void Scenario::validate_weights(const std::string& what, std::span<const double> weights) const {
  if (static_cast<int>(weights.size()) != num_objectives()) {
    throw InvalidInput(what + ": needs " + std::to_string(num_objectives()) + " weights (one per objective), got " +
                       std::to_string(weights.size()));
  }
  double sum = 0.0;
  for (double w : weights) {
    require_in_range(what, w, 0.0, 1.0);
    sum += w;
  }
  if (std::abs(sum - 1.0) > 1e-9) {
    throw InvalidInput(what + ": weights sum to " + format_value(sum) + ", must sum to 1");
  }
}

void Scenario::spend(std::span<double> spent, int outcome, int action) const {
  for (int k = 0; k < num_objectives(); ++k) {
    const Objective& o = objectives_[k];
    spent[k] += o.world_cost[outcome][action];
    if (o.floored) spent[k] = std::min(spent[k], o.budget);
  }
}

void Scenario::validate_action(const std::string& what, int action) const {
  if (action < 0 || action >= num_actions()) {
    throw InvalidInput(what + ": " + std::to_string(action) + " is outside [0, " + std::to_string(num_actions() - 1) +
                       "]");
  }
}

Scenario search_and_threat(const SearchThreatCosts& c) {
  Objective health{"health",
                   "points",
                   c.start_health,
                   /*model*/ {{0.0, 0.0}, {c.health_cost, 0.0}},
                   /*world*/ {{0.0, 0.0}, {c.health_loss, 0.0}},
                   /*floored*/ true};
  const double alone = c.search_time_s, armored = c.search_time_s + c.deploy_time_s;
  Objective time{"time", "s", c.time_budget_s,
                 /*model*/ {{0.0, c.time_cost}, {0.0, c.time_cost}},
                 /*world*/ {{alone, armored}, {alone, armored}}};
  return Scenario("search-and-threat", {"alone", "armored-robot"}, {health, time});
}

}  // namespace tava

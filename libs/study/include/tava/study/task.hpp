// The task of a study (model.md §1, §8): its objectives and actions, with the model's and the world's cost tables
// cost[objective][outcome][action] (outcome 0 = no threat, 1 = threat). A study file defines one with
// [[objective]] and [[action]] tables (docs/scenarios.md); without them the study runs the paper's search-and-threat
// task, built from [model] health_cost/time_cost, [world] and [testbed] deploy_wait_s/search_wait_s. Outcomes come
// from the [layout] generator (a threat at exactly round(fraction · N) sites, the drone's after-scan level).
#pragma once

#include <string>
#include <vector>

#include "tava/core/scenario.hpp"

namespace tava::study {

struct ObjectiveSpec {
  std::string id;     // [a-z][a-z0-9_]*: the objective's columns in the data (data.md, "Scenarios beyond the paper")
  std::string label;  // as the page and the report show it, e.g. "Health"
  std::string unit;   // of the world's amounts, e.g. "points", "s"
  double budget = 100.0;        // world: the start amount of a floored objective, else the allowance (model.md §7)
  bool floored = false;         // a resource that runs out: the amount left never below 0 (health)
  std::string display = "bar";  // the page: "bar" (the amount left of the budget) or "clock" (the amount used)
  std::vector<std::vector<double>> model_cost;  // [outcome][action], the agent's units (model.md §2)
  std::vector<std::vector<double>> world_cost;  // [outcome][action], what the participant sees, in `unit`
  bool operator==(const ObjectiveSpec&) const = default;
};

struct ActionSpec {
  std::string id;           // [a-z][a-z0-9_]*
  std::string label;        // the page's button and the report's name, e.g. "Send the drone in first"
  std::string description;  // the page: what happens while the action plays out
  double wait_s = 1.0;      // real seconds the page waits while it plays out
  bool operator==(const ActionSpec&) const = default;
};

struct Task {
  std::vector<ObjectiveSpec> objectives;
  std::vector<ActionSpec> actions;

  [[nodiscard]] int num_objectives() const { return static_cast<int>(objectives.size()); }
  [[nodiscard]] int num_actions() const { return static_cast<int>(actions.size()); }
  [[nodiscard]] std::vector<std::string> objective_ids() const;
  // The core's scenario of these tables (validate() first).
  [[nodiscard]] Scenario scenario() const;
  // Throws InvalidInput naming the key (objective.<id>.model_cost, action[2].id, …): ids, shapes (2 rows of one
  // cost per action), non-finite or negative costs, and an action that costs no more than every other on every
  // objective and outcome (it would be best for every weight: nothing could be learned).
  void validate() const;
  bool operator==(const Task&) const = default;
};

// The paper's task (model.md §1): objectives health (floored, a bar) and time (a clock), actions alone and
// armored-robot, the page's waits of [testbed]. Its scenario is search_and_threat(costs).
Task paper_task(const SearchThreatCosts& costs, double search_wait_s, double deploy_wait_s);

}  // namespace tava::study

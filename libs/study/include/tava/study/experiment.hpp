// A study compiled once for running it: the validated definition, the scenario, the robot's model (with the
// trust prior fitted to the population for trust_estimation = "map"), its weight prior b_0 and the layouts of
// the mission positions. The simulator (sim::StudyRunner) and the experiment server (server::Service) hold
// one each, so both build a participant's agent the same way (`session_config`).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tava/core/irl.hpp"
#include "tava/core/layout.hpp"
#include "tava/core/session.hpp"
#include "tava/study/study.hpp"

namespace tava::study {

class Experiment {
 public:
  // Sets layout.sites to sites, validates (InvalidInput naming the key), loads the prior and the population.
  explicit Experiment(Study study);

  [[nodiscard]] const Study& study() const { return study_; }
  [[nodiscard]] const std::shared_ptr<const Scenario>& scenario() const { return scenario_; }
  [[nodiscard]] const ModelConfig& model() const { return model_; }
  [[nodiscard]] const std::shared_ptr<const WeightBelief>& prior() const { return prior_; }
  // The prior column of missions.csv for the learning strategies: "uniform", "informed" or the prior file's stem.
  [[nodiscard]] const std::string& prior_name() const { return prior_name_; }
  // The layout of mission position `mission` (1-based).
  [[nodiscard]] const MissionLayout& layout(int mission) const;
  // The town map of mission position `mission` (1-based): the sites' places on the route, in [0, 1]², drawn
  // from the layout's seed (a serpentine through a grid, turned and jittered: each mission its own town, the
  // same for every participant). Display only: the model never sees it.
  [[nodiscard]] const std::vector<std::pair<double, double>>& route(int mission) const;
  // The strategy of mission `mission` (1-based) for Latin-square row `latin_row` (taken modulo the rows).
  [[nodiscard]] Strategy strategy(int latin_row, int mission) const;
  // The agent of a mission: the study's scenario, model and prior, `strategy`, the prior threats of mission
  // position `mission` (1-based; 0: none, the caller sets them) and, for the aligned baseline, the robot's
  // weights aligned with `preference` (the participant's stated or, simulated, true weights).
  [[nodiscard]] SessionConfig session_config(Strategy strategy, int mission, const Weights& preference) const;

 private:
  Study study_;
  std::shared_ptr<const Scenario> scenario_;
  ModelConfig model_;
  std::shared_ptr<const WeightBelief> prior_;
  std::string prior_name_;
  std::vector<MissionLayout> layouts_;
  std::vector<std::vector<std::pair<double, double>>> routes_;
};

}  // namespace tava::study

// A standalone agent of a study, as the agent API (libs/server agents.cpp) and the Python Session
// (python/src/module.cpp) build it: its defaults stated once.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tava/core/error.hpp"
#include "tava/core/queries.hpp"
#include "tava/core/session.hpp"
#include "tava/study/experiment.hpp"

namespace tava::study {

// The agent's number of sites: `sites` when given, else the study's N.
inline int agent_sites(const Study& study, std::optional<int> sites) {
  return sites.value_or(study.sites);
}

// Its prior threats when none are given: the study's prior threat at each of its `sites` sites.
inline std::vector<double> agent_prior_threats(const Study& study, int sites) {
  return std::vector<double>(static_cast<std::size_t>(sites), study.layout.prior_threat);
}

// The robot's weights: `robot_weights` when given (one per objective of the task, each in [0, 1], summing to 1
// ±1e-6), or for a task of 2 objectives `robot_health_weight` w (in [0, 1]: {w, 1 − w}); else the strategy's own
// (none here). InvalidInput naming the key: both given, a wrong count or sum, robot_health_weight for m ≠ 2, the
// aligned strategy without either.
inline std::optional<Weights> agent_robot_weights(int objectives, Strategy strategy,
                                                  std::optional<double> robot_health_weight,
                                                  const std::optional<Weights>& robot_weights = std::nullopt) {
  if (robot_weights && robot_health_weight)
    throw InvalidInput("robot_health_weight: give either it or robot_weights, not both");
  if (robot_weights) {
    const Weights& w = *robot_weights;
    if (static_cast<int>(w.size()) != objectives) {
      throw InvalidInput("robot_weights: " + std::to_string(w.size()) + " weights, needs one per objective (" +
                         std::to_string(objectives) + ")");
    }
    double sum = 0.0;
    for (std::size_t k = 0; k < w.size(); ++k) {
      require_in_range("robot_weights[" + std::to_string(k + 1) + "]", w[k], query_range::unit);
      sum += w[k];
    }
    if (std::abs(sum - 1.0) > 1e-6)
      throw InvalidInput("robot_weights: sum to " + format_value(sum) + ", must sum to 1 (±1e-6)");
    return w;
  }
  if (robot_health_weight) {
    if (objectives != 2) {
      throw InvalidInput("robot_health_weight: only for a task of 2 objectives; this study has " +
                         std::to_string(objectives) + ": give robot_weights");
    }
    require_in_range("robot_health_weight", *robot_health_weight, query_range::unit);
    return Weights{*robot_health_weight, 1.0 - *robot_health_weight};
  }
  if (strategy == Strategy::aligned) {
    throw InvalidInput(objectives == 2 ? "robot_health_weight: required for the aligned strategy (the health weight in "
                                         "[0, 1] to align with; or robot_weights)"
                                       : "robot_weights: required for the aligned strategy (one weight per objective, "
                                         "summing to 1, to align with)");
  }
  return std::nullopt;
}

// The agent's session: the study's model, prior and strategy, the robot's weights above, the prior threats.
inline SessionConfig agent_session_config(const Experiment& experiment, Strategy strategy,
                                          std::optional<double> robot_health_weight, std::vector<double> prior_threats,
                                          const std::optional<Weights>& robot_weights = std::nullopt) {
  SessionConfig config = experiment.session_config(strategy, 0, {});
  if (const auto weights =
          agent_robot_weights(experiment.scenario()->num_objectives(), strategy, robot_health_weight, robot_weights))
    config.robot_weights = *weights;
  config.prior_threats = std::move(prior_threats);
  return config;
}

}  // namespace tava::study

// A standalone agent of a study, as the agent API (libs/server agents.cpp) and the Python Session
// (python/src/module.cpp) build it: its defaults stated once.
#pragma once

#include <optional>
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

// The robot's weights: aligned with `robot_health_weight` (in [0, 1]) when given, else the strategy's own (none
// here); InvalidInput for the aligned strategy without one.
inline std::optional<Weights> agent_robot_weights(Strategy strategy, std::optional<double> robot_health_weight) {
  if (robot_health_weight) {
    require_in_range("robot_health_weight", *robot_health_weight, query_range::unit);
    return Weights{*robot_health_weight, 1.0 - *robot_health_weight};
  }
  if (strategy == Strategy::aligned) {
    throw InvalidInput(
        "robot_health_weight: required for the aligned strategy (the health weight in [0, 1] to align with)");
  }
  return std::nullopt;
}

// The agent's session: the study's model, prior and strategy, the robot's weights above, the prior threats.
inline SessionConfig agent_session_config(const Experiment& experiment, Strategy strategy,
                                          std::optional<double> robot_health_weight,
                                          std::vector<double> prior_threats) {
  SessionConfig config = experiment.session_config(strategy, 0, {});
  if (const auto weights = agent_robot_weights(strategy, robot_health_weight)) config.robot_weights = *weights;
  config.prior_threats = std::move(prior_threats);
  return config;
}

}  // namespace tava::study

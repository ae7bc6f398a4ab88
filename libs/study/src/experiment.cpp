#include "tava/study/experiment.hpp"

#include <filesystem>

#include "tava/core/trust.hpp"
#include "tava/study/prior_file.hpp"

namespace tava::study {

Experiment::Experiment(Study study) : study_(std::move(study)) {
  study_.layout.sites = study_.sites;
  study_.validate();
  scenario_ = std::make_shared<const Scenario>(study_.scenario());
  model_ = study_.model;
  if (model_.trust.estimation == TrustEstimation::maximum_a_posteriori) {
    const auto population = load_trust_population(study_.population, model_.trust.bounds);
    model_.trust.prior = fit_population_prior(population.members, model_.trust.bounds);
  }
  auto grid = std::make_shared<const WeightGrid>(scenario_->num_objectives(), model_.grid_step);
  prior_ = std::make_shared<const WeightBelief>(make_prior(study_.prior, *scenario_, grid));
  prior_name_ = study_.prior == "uniform" || study_.prior == "informed"
                    ? study_.prior
                    : std::filesystem::path(study_.prior).stem().string();
  for (std::uint64_t seed : study_.layout_seeds) layouts_.push_back(generate_layout(seed, study_.layout));
}

const MissionLayout& Experiment::layout(int mission) const {
  if (mission < 1 || mission > static_cast<int>(layouts_.size())) {
    throw InvalidInput("mission: " + std::to_string(mission) + " is outside [1, " + std::to_string(layouts_.size()) +
                       "]");
  }
  return layouts_[static_cast<std::size_t>(mission - 1)];
}

Strategy Experiment::strategy(int latin_row, int mission) const {
  const auto& order = study_.latin_square[static_cast<std::size_t>(latin_row) % study_.latin_square.size()];
  return study_.strategies[static_cast<std::size_t>(order[static_cast<std::size_t>(mission - 1)])];
}

SessionConfig Experiment::session_config(Strategy strategy, int mission, const Weights& preference) const {
  SessionConfig config;
  config.scenario = scenario_;
  config.model = model_;
  config.strategy = strategy;
  config.prior = prior_;
  if (strategy == Strategy::aligned) config.robot_weights = preference;
  if (mission > 0) config.prior_threats = layout(mission).prior_threat;
  return config;
}

}  // namespace tava::study

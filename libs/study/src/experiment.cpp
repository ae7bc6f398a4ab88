#include "tava/study/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "tava/core/rng.hpp"
#include "tava/core/trust.hpp"
#include "tava/study/prior_file.hpp"

namespace tava::study {

namespace {

// A serpentine through a ceil(√n)-column grid, mirrored and transposed as the seed says, each site moved by up to
// a quarter cell; coordinates rounded to 1/1000.
std::vector<std::pair<double, double>> town_route(int sites, std::uint64_t seed) {
  Rng rng = Rng::derive(seed, {0x746f776eULL});  // "town": its own stream, apart from the layout's
  const bool flip_x = rng.uniform() < 0.5, flip_y = rng.uniform() < 0.5, transpose = rng.uniform() < 0.5;
  const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(sites)))));
  const int rows = (sites + cols - 1) / cols;
  std::vector<std::pair<double, double>> route;
  for (int i = 0; i < sites; ++i) {
    const int r = i / cols, c = (r % 2 == 0) ? i % cols : cols - 1 - i % cols;
    double x = (c + 0.5 + 0.5 * (rng.uniform() - 0.5)) / cols;
    double y = (r + 0.5 + 0.5 * (rng.uniform() - 0.5)) / rows;
    if (flip_x) x = 1.0 - x;
    if (flip_y) y = 1.0 - y;
    if (transpose) std::swap(x, y);
    route.emplace_back(std::round(1000.0 * x) / 1000.0, std::round(1000.0 * y) / 1000.0);
  }
  return route;
}

}  // namespace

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
  for (std::uint64_t seed : study_.layout_seeds) {
    layouts_.push_back(generate_layout(seed, study_.layout));
    routes_.push_back(town_route(study_.sites, seed));
  }
}

const std::vector<std::pair<double, double>>& Experiment::route(int mission) const {
  (void)layout(mission);  // the range check
  return routes_[static_cast<std::size_t>(mission - 1)];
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

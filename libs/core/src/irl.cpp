#include "tava/core/irl.hpp"

#include <cmath>

#include "tava/core/config.hpp"
#include "tava/core/error.hpp"

namespace tava {

WeightGrid::WeightGrid(int num_objectives, double step) : m_(num_objectives), step_(step) {
  if (num_objectives < 1) throw InvalidInput("weight grid: needs at least 1 objective");
  require_in_range("weight grid step", step, model_range::grid_step);
  const double divisions = 1.0 / step;
  const long k = std::lround(divisions);
  if (std::abs(divisions - static_cast<double>(k)) > 1e-9 * divisions) {
    throw InvalidInput("weight grid step: " + format_value(step) + " must divide 1 (e.g. 0.05, 0.1, 0.25)");
  }
  divisions_ = k;
  // Enumerate compositions of k into m parts, first coordinate outermost and ascending.
  std::vector<long> counts(m_, 0);
  const auto emit = [&](auto&& self, int coordinate, long remaining) -> void {
    if (coordinate == m_ - 1) {
      counts[coordinate] = remaining;
      for (long c : counts) {
        points_.push_back(static_cast<double>(c) / static_cast<double>(k));
        counts_.push_back(c);
      }
      if (points_.size() > 50'000'000) throw InvalidInput("weight grid: too many points; use a larger step");
      return;
    }
    for (long c = 0; c <= remaining; ++c) {
      counts[coordinate] = c;
      self(self, coordinate + 1, remaining - c);
    }
  };
  emit(emit, 0, k);
}

std::size_t WeightGrid::find(std::span<const double> weights) const {
  for (std::size_t i = 0; i < size(); ++i) {
    bool same = true;
    for (int j = 0; j < m_; ++j) same = same && std::abs(point(i)[j] - weights[j]) < 1e-9;
    if (same) return i;
  }
  return size();
}

WeightBelief::WeightBelief(std::shared_ptr<const WeightGrid> grid, std::vector<double> prob)
    : grid_(std::move(grid)), prob_(std::move(prob)), scratch_(prob_.size()) {}

WeightBelief WeightBelief::uniform(std::shared_ptr<const WeightGrid> grid) {
  const std::size_t n = grid->size();
  return {std::move(grid), std::vector<double>(n, 1.0 / static_cast<double>(n))};
}

WeightBelief WeightBelief::from_values(std::shared_ptr<const WeightGrid> grid, std::vector<double> values) {
  if (values.size() != grid->size()) {
    throw InvalidInput("prior: has " + std::to_string(values.size()) + " probabilities, the weight grid has " +
                       std::to_string(grid->size()) + " points");
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!(values[i] >= 0.0) || !std::isfinite(values[i])) {
      throw InvalidInput("prior: probability " + std::to_string(i) + " is " + format_value(values[i]) +
                         ", must be finite and non-negative");
    }
    sum += values[i];
  }
  if (!(sum > 0.0)) throw InvalidInput("prior: probabilities sum to 0");
  for (double& v : values) v /= sum;
  return {std::move(grid), std::move(values)};
}

WeightBelief WeightBelief::dirichlet(std::shared_ptr<const WeightGrid> grid, std::span<const double> concentration) {
  if (static_cast<int>(concentration.size()) != grid->num_objectives()) {
    throw InvalidInput("prior concentration: needs " + std::to_string(grid->num_objectives()) + " values, got " +
                       std::to_string(concentration.size()));
  }
  for (double c : concentration) require_in_range("prior concentration", c, 1.0, 1e6);
  std::vector<double> values(grid->size());
  for (std::size_t i = 0; i < grid->size(); ++i) {
    double log_density = 0.0;
    bool zero = false;
    for (int j = 0; j < grid->num_objectives(); ++j) {
      const double w = grid->point(i)[j];
      if (concentration[j] == 1.0) continue;
      if (w <= 0.0) {
        zero = true;
        break;
      }
      log_density += (concentration[j] - 1.0) * std::log(w);
    }
    values[i] = zero ? 0.0 : std::exp(log_density);
  }
  return from_values(std::move(grid), std::move(values));
}

Weights WeightBelief::mean() const {
  // Σ_i b_i·count_ij / k: summing integer multiples of the step and dividing once keeps symmetric beliefs
  // exact (the uniform prior's mean is (0.5, 0.5), not 0.49999999999999994).
  // Neumaier-compensated sums, so the result is the correctly rounded sum in practice.
  const int m = grid_->num_objectives();
  Weights mean(m, 0.0);
  for (int j = 0; j < m; ++j) {
    double sum = 0.0, compensation = 0.0;
    for (std::size_t i = 0; i < prob_.size(); ++i) {
      const double term = prob_[i] * static_cast<double>(grid_->count(i, j));
      const double t = sum + term;
      compensation += std::abs(sum) >= std::abs(term) ? (sum - t) + term : (term - t) + sum;
      sum = t;
    }
    mean[j] = (sum + compensation) / static_cast<double>(grid_->divisions());
  }
  return mean;
}

bool WeightBelief::update(const Scenario& scenario, BehaviourModel model, double kappa, int recommended, int action,
                          double trust, double threat_level) {
  const int n = scenario.num_actions();
  double expected[16], probs[16];
  std::vector<double> big_expected, big_probs;
  double* er = expected;
  double* pr = probs;
  if (n > 16) {
    big_expected.resize(n);
    big_probs.resize(n);
    er = big_expected.data();
    pr = big_probs.data();
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < prob_.size(); ++i) {
    if (prob_[i] == 0.0) {
      scratch_[i] = 0.0;
      continue;
    }
    scenario.expected_rewards(grid_->point(i), threat_level, {er, static_cast<std::size_t>(n)});
    action_probabilities(model, {er, static_cast<std::size_t>(n)}, kappa, recommended, trust,
                         {pr, static_cast<std::size_t>(n)});
    sum += scratch_[i] = pr[action] * prob_[i];
  }
  if (!(sum > 0.0)) return false;
  for (std::size_t i = 0; i < prob_.size(); ++i) prob_[i] = scratch_[i] / sum;
  return true;
}

}  // namespace tava

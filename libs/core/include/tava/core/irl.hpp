// Bayesian inverse reinforcement learning over the human's reward weights on a grid over the weight
// simplex (model.md §6, paper eq. 7).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "tava/core/behaviour.hpp"
#include "tava/core/scenario.hpp"

namespace tava {

// All points of the m-simplex whose coordinates are multiples of `step` (1/step must be an integer).
// For m = 2 and step 0.05: w_h ∈ {0, 0.05, …, 1}, w_t = 1 − w_h, in that order.
class WeightGrid {
 public:
  WeightGrid(int num_objectives, double step);
  [[nodiscard]] int num_objectives() const { return m_; }
  [[nodiscard]] double step() const { return step_; }
  [[nodiscard]] std::size_t size() const { return points_.size() / m_; }
  [[nodiscard]] std::span<const double> point(std::size_t i) const {
    return {points_.data() + i * m_, static_cast<std::size_t>(m_)};
  }
  [[nodiscard]] std::size_t find(std::span<const double> weights) const;  // index of a grid point; size() if absent
  // Point i as integer multiples of the step: point(i)[j] = count(i, j) / divisions().
  [[nodiscard]] long count(std::size_t i, int j) const { return counts_[i * m_ + j]; }
  [[nodiscard]] long divisions() const { return divisions_; }

 private:
  int m_;
  double step_;
  long divisions_ = 1;
  std::vector<double> points_;
  std::vector<long> counts_;
};

// A probability distribution over a WeightGrid.
class WeightBelief {
 public:
  static WeightBelief uniform(std::shared_ptr<const WeightGrid> grid);
  // Explicit probabilities (e.g. from a prior file): non-negative, finite, positive sum; normalised here.
  static WeightBelief from_values(std::shared_ptr<const WeightGrid> grid, std::vector<double> values);
  // Dirichlet(concentration) density at the grid points, normalised over the grid (for m = 2 a discretised
  // Beta(c_0, c_1) over the health weight). Concentrations must be ≥ 1 (the grid holds the simplex's edges).
  static WeightBelief dirichlet(std::shared_ptr<const WeightGrid> grid, std::span<const double> concentration);

  [[nodiscard]] const WeightGrid& grid() const { return *grid_; }
  [[nodiscard]] std::shared_ptr<const WeightGrid> grid_ptr() const { return grid_; }
  [[nodiscard]] std::span<const double> probabilities() const { return prob_; }
  [[nodiscard]] Weights mean() const;

  // b'(w) ∝ P(a^h = action | a^r = recommended, trust, s; w)·b(w) with E R^h(·) at the after-scan threat
  // level s. Returns false (and leaves the belief unchanged) when the observation has probability zero
  // under every weight with positive belief, which some behaviour models allow.
  bool update(const Scenario& scenario, BehaviourModel model, double kappa, int recommended, int action, double trust,
              double threat_level);

 private:
  WeightBelief(std::shared_ptr<const WeightGrid> grid, std::vector<double> prob);
  std::shared_ptr<const WeightGrid> grid_;
  std::vector<double> prob_;
  std::vector<double> scratch_;
};

// The project's default informed prior (model.md §6, an assumption: no public file holds the paper's):
// a discretised Beta(8.06, 1.94) over the health weight, whose continuous mean is 0.806.
constexpr double kInformedPriorConcentration[2] = {8.06, 1.94};

}  // namespace tava

#include "tava/core/behaviour.hpp"

#include <algorithm>
#include <cmath>

namespace tava {

std::string_view to_string(BehaviourModel model) {
  switch (model) {
    case BehaviourModel::bounded_rationality_disuse:
      return "brd";
    case BehaviourModel::reverse_psychology:
      return "reverse-psychology";
    case BehaviourModel::disuse:
      return "disuse";
  }
  return "?";
}

std::optional<BehaviourModel> behaviour_model_from_string(std::string_view name) {
  if (name == "brd" || name == "bounded-rationality-disuse") return BehaviourModel::bounded_rationality_disuse;
  if (name == "reverse-psychology") return BehaviourModel::reverse_psychology;
  if (name == "disuse") return BehaviourModel::disuse;
  return std::nullopt;
}

void not_following_distribution(BehaviourModel model, std::span<const double> expected_reward, double kappa,
                                int recommended, std::span<double> out) {
  const auto n = expected_reward.size();
  switch (model) {
    case BehaviourModel::bounded_rationality_disuse: {
      const double top = *std::max_element(expected_reward.begin(), expected_reward.end());
      double sum = 0.0;
      for (std::size_t b = 0; b < n; ++b) sum += out[b] = std::exp(kappa * (expected_reward[b] - top));
      for (std::size_t b = 0; b < n; ++b) out[b] /= sum;
      return;
    }
    case BehaviourModel::reverse_psychology: {
      const double share = 1.0 / static_cast<double>(n - 1);
      for (std::size_t b = 0; b < n; ++b) out[b] = static_cast<int>(b) == recommended ? 0.0 : share;
      return;
    }
    case BehaviourModel::disuse: {
      const double top = *std::max_element(expected_reward.begin(), expected_reward.end());
      const double tolerance = 1e-12 * std::max(1.0, std::abs(top));
      int best = 0;
      for (std::size_t b = 0; b < n; ++b) best += expected_reward[b] >= top - tolerance;
      for (std::size_t b = 0; b < n; ++b) out[b] = expected_reward[b] >= top - tolerance ? 1.0 / best : 0.0;
      return;
    }
  }
}

void action_probabilities(BehaviourModel model, std::span<const double> expected_reward, double kappa, int recommended,
                          double trust, std::span<double> out) {
  not_following_distribution(model, expected_reward, kappa, recommended, out);
  for (std::size_t b = 0; b < expected_reward.size(); ++b) out[b] *= 1.0 - trust;
  out[recommended] += trust;
}

}  // namespace tava

// Human trust-behaviour models (model.md §4). Every model here has the form
//     P(a^h = b | a^r = a, t) = t·[b = a] + (1 − t)·u_b(a)
// where u(a) is the model's "not following" distribution over actions:
//   bounded-rationality disuse (paper eq. 5): u = softmax(κ·E R^h), independent of a;
//   reverse psychology (Guo et al. 2021):     u uniform over the actions other than a (the opposite for n = 2);
//   disuse:                                   u uniform over the myopically best actions (argmax E R^h).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace tava {

enum class BehaviourModel { bounded_rationality_disuse, reverse_psychology, disuse };

std::string_view to_string(BehaviourModel model);
std::optional<BehaviourModel> behaviour_model_from_string(
    std::string_view name);  // "brd", "reverse-psychology", "disuse"

// Fills out[b] = u_b(recommended). expected_reward[b] = E R^h(b) with the human weights the model assumes.
void not_following_distribution(BehaviourModel model, std::span<const double> expected_reward, double kappa,
                                int recommended, std::span<double> out);

// Fills out[b] = P(a^h = b | a^r = recommended, trust). Sums to 1.
void action_probabilities(BehaviourModel model, std::span<const double> expected_reward, double kappa, int recommended,
                          double trust, std::span<double> out);

}  // namespace tava

// The robot's interaction strategies (model.md §6, paper "Experiment Design").
#pragma once

#include <optional>
#include <string_view>

namespace tava {

enum class Strategy {
  non_learner,           // assumes the human shares the robot's weights w^r; never updates b
  non_adaptive_learner,  // learns ŵ for p_j and the behaviour model; optimizes w^r
  adaptive_learner,      // learns ŵ and optimizes it (w^r := ŵ before every solve)
  aligned,               // baseline: a non-learner whose w^r is the human's true weights (a-priori aligned)
};

struct StrategyTraits {
  bool updates_belief;        // runs the IRL update after each site
  bool models_with_estimate;  // ŵ (else w^r) for p_j and the behaviour model
  bool optimizes_estimate;    // ŵ (else w^r) is the reward the MDP optimizes
};

constexpr StrategyTraits traits(Strategy s) {
  switch (s) {
    case Strategy::non_learner:
      return {false, false, false};
    case Strategy::non_adaptive_learner:
      return {true, true, false};
    case Strategy::adaptive_learner:
      return {true, true, true};
    case Strategy::aligned:
      return {false, false, false};
  }
  return {false, false, false};
}

// Names as in data.md: "non-learner", "non-adaptive-learner", "adaptive-learner", "aligned".
std::string_view to_string(Strategy s);
std::optional<Strategy> strategy_from_string(std::string_view name);

}  // namespace tava

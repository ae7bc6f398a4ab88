#include "tava/core/strategy.hpp"

namespace tava {

std::string_view to_string(Strategy s) {
  switch (s) {
    case Strategy::non_learner:
      return "non-learner";
    case Strategy::non_adaptive_learner:
      return "non-adaptive-learner";
    case Strategy::adaptive_learner:
      return "adaptive-learner";
    case Strategy::aligned:
      return "aligned";
  }
  return "?";
}

std::optional<Strategy> strategy_from_string(std::string_view name) {
  for (Strategy s :
       {Strategy::non_learner, Strategy::non_adaptive_learner, Strategy::adaptive_learner, Strategy::aligned})
    if (name == to_string(s)) return s;
  return std::nullopt;
}

}  // namespace tava

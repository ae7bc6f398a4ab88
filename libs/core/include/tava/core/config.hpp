// Every constant of the robot's model (model.md), with the paper's defaults. Studies override any of them.
#pragma once

#include <string_view>

#include "tava/core/behaviour.hpp"
#include "tava/core/error.hpp"
#include "tava/core/trust.hpp"

namespace tava {

// Which trust the IRL update uses at site i: the human's last report before the choice (the pre-mission
// report at the first site), or the robot's current Beta-mean estimate.
enum class IrlTrust { last_report, estimate };
std::string_view to_string(IrlTrust source);

// The accepted ranges of ModelConfig's numbers: the one source for ModelConfig::validate() and for the
// study-file descriptors of [model] (libs/study params.hpp), so the two cannot disagree.
namespace model_range {
inline constexpr Range kappa{0.0, 1e6};
inline constexpr Range gamma{0.0, 1.0};
// 1e-4 keeps a two-objective grid at 10001 points (the belief every session holds and updates per site);
// WeightGrid itself, the study file and the CLI's `--step` accept the same.
inline constexpr Range grid_step{1e-4, 1.0};
inline constexpr Range bound{1e-6, 1e6};  // the estimator's bounds of α0, β0 and of v_s, v_f
inline constexpr Range report_floor{1e-9, 0.5};
inline constexpr Range report_ceiling{0.5, 1.0 - 1e-9};
inline constexpr Range initial_rate{1e-6, 1e6};  // initial v_s, v_f: clipped into the rate bounds, which lie here
inline constexpr Range gradient_tolerance{1e-14, 1.0};
inline constexpr Range max_evaluations{1, 1000000};
}  // namespace model_range

struct ModelConfig {
  double kappa = 0.2;       // rationality in the robot's behaviour model
  double gamma = 0.9;       // MDP discount
  double grid_step = 0.05;  // IRL grid over the weight simplex
  BehaviourModel behaviour = BehaviourModel::bounded_rationality_disuse;
  IrlTrust irl_trust = IrlTrust::last_report;
  TrustFitOptions trust;  // bounds, clipping, initial guess, convergence, MLE or MAP

  void validate() const;  // throws InvalidInput naming the field (ranges: model_range)
};

}  // namespace tava

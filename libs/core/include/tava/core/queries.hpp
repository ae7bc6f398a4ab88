// One-shot questions to the model, with their defaults and accepted ranges: the recommendation at one site
// (`tava solve`), the IRL posterior after observed choices (`tava irl`) and the trust fit to a mission's
// reports (`tava fit-trust`). The CLI and the Python module both call these, so the two validate alike.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "tava/core/config.hpp"
#include "tava/core/error.hpp"
#include "tava/core/irl.hpp"
#include "tava/core/layout.hpp"
#include "tava/core/mdp.hpp"
#include "tava/core/scenario.hpp"
#include "tava/core/trust.hpp"

namespace tava {

// The accepted ranges of the queries' inputs (the CLI's options and the Python arguments).
namespace query_range {
inline constexpr long sites_left_lo = 1, sites_left_hi = layout_range::kMaxSites;
inline constexpr long count_lo = 0, count_hi = 1000000;  // successes, failures so far
inline constexpr Range theta_shape{1e-9, 1e9};           // α0, β0
inline constexpr Range theta_rate{0.0, 1e9};             // v_s, v_f
inline constexpr Range unit{0.0, 1.0};                   // threat levels, weights, trust
inline constexpr Range cost = cost_range::model_cost;    // model costs H, C
}  // namespace query_range

// The search-and-threat scenario with model costs H (health_cost) and C (time_cost); InvalidInput outside
// query_range::cost.
Scenario search_and_threat_with_costs(double health_cost, double time_cost);

struct SiteQuery {
  int sites_left = 40;                        // K, including this site
  double after_scan = 0.0;                    // s at this site
  double prior_threat = 0.575;                // d at the later sites
  double robot_health_weight = 0.5;           // w^r_health, the weight the MDP optimizes
  std::optional<double> model_health_weight;  // the human's health weight in the behaviour model; default w^r
  // Any task (m objectives): the weights themselves, in the scenario's objective order; they replace the two
  // health weights above (robot_weights is required unless the scenario has 2 objectives).
  std::optional<Weights> robot_weights, model_weights;
  TrustParams theta;
  int successes = 0, failures = 0;
  void validate() const;  // InvalidInput naming the field (sites_left, after_scan, theta.alpha0, …)
};
// The trust-aware MDP of model.md §5 over the K sites [s, d, …, d]; `model` supplies κ, γ and the behaviour.
// InvalidInput for weights that are not on the scenario's simplex.
MdpSolution solve_site(const Scenario& scenario, const ModelConfig& model, const SiteQuery& query);

struct ChoiceObservation {
  int recommendation = 0;   // an action of the scenario, 0..n−1
  int action = 0;           // 0..n−1
  double trust = 0.0;       // [0, 1]; clipped like a trust report (model.md §3) before the update, as in a Session
  double after_scan = 0.0;  // [0, 1]
};
// Validates `observation` (InvalidInput names `what` and the field), then updates `belief` (paper eq. 7).
// Returns whether the belief changed (false: the observation is impossible under every weight).
bool observe_choice(WeightBelief& belief, const Scenario& scenario, const ModelConfig& model,
                    const ChoiceObservation& observation, const std::string& what);

struct TrustReport {
  int performance = 0;  // the robot's p_j at the site: 1 success, 0 failure
  double trust = 0.0;   // the report after the site, [0, 1]
};
struct TrustReportsFit {
  TrustFit fit;
  TrustParams start;  // the initial guess from the pre-mission report
  int successes = 0, failures = 0;
};
// Fits θ to the pre-mission report `initial` and the per-site reports (successes and failures counted in
// order), from the initial guess. InvalidInput names the site and the field.
TrustReportsFit fit_trust_reports(const TrustFitOptions& options, double initial, std::span<const TrustReport> reports);

}  // namespace tava

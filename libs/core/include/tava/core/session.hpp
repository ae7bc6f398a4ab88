// The per-site interaction loop as a state machine (model.md §6). The simulator and the experiment
// server drive the same Session, so simulated and real participants produce the same records.
//
//   Session s(config, initial_trust_report);      // fits θ to the pre-mission report
//   while (!s.finished()) {
//     const Prompt& p = s.prompt(after_scan);      // recommend for the current site
//     SiteRecord r = s.submit({action, threat, trust_report});
//   }
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "tava/core/config.hpp"
#include "tava/core/irl.hpp"
#include "tava/core/mdp.hpp"
#include "tava/core/scenario.hpp"
#include "tava/core/strategy.hpp"
#include "tava/core/trust.hpp"

namespace tava {

struct SessionConfig {
  std::shared_ptr<const Scenario> scenario;
  ModelConfig model;
  Strategy strategy = Strategy::adaptive_learner;
  std::shared_ptr<const WeightBelief> prior;       // b_0; its grid must match model.grid_step and the scenario
  std::optional<Weights> robot_weights;            // w^r; defaults to the prior mean (required for `aligned`)
  std::vector<double> prior_threats;               // d_i per site; N = size ≥ 1
  std::shared_ptr<TrustFitCache> trust_fit_cache;  // optional: trust fits shared with other sessions (same results)
};

struct Prompt {
  int site = 0;  // 0-based
  double after_scan = 0.0;
  int recommendation = 0;
  std::vector<double> q;  // Q_a(0, 0) per action
  double trust_estimate = 0.0;
  Weights optimized_weights;  // the weights the MDP optimized for this recommendation
};

struct Response {
  int action = 0;             // the human's choice a^h
  int threat = 0;             // the revealed outcome D ∈ {0, 1}
  double trust_report = 0.0;  // post-site report in [0, 1]
};

struct SiteRecord {
  int site = 0;  // 0-based
  double prior_threat = 0.0, after_scan = 0.0;
  int threat = 0, recommendation = 0, action = 0;
  bool agreed = false, success = false;
  double trust_report = 0.0;        // as given, [0, 1]
  double trust_estimate = 0.0;      // Beta mean with the refitted θ and the updated counts
  Weights weight_estimate;          // posterior mean after the update (the prior mean if never updated)
  bool belief_updated = false;      // false when the strategy does not learn, or the observation was impossible
  TrustFit fit;                     // θ after the refit, with its diagnostics
  std::vector<double> world_spent;  // cumulative world cost per objective after this site
};

class Session {
 public:
  enum class Phase { awaiting_prompt, awaiting_response, finished };

  // Validates the configuration (InvalidInput names the field) and fits θ to the pre-mission report.
  Session(SessionConfig config, double initial_trust_report);

  // Recommendation for the current site. Calling it again before submit() with the same scan returns the
  // same prompt; with another scan, or after the last site, throws StateError.
  const Prompt& prompt(double after_scan);
  // Completes the current site. Throws StateError unless a prompt is open; InvalidInput for bad values.
  SiteRecord submit(const Response& response);

  [[nodiscard]] Phase phase() const { return phase_; }
  [[nodiscard]] bool finished() const { return phase_ == Phase::finished; }
  [[nodiscard]] int site() const { return site_; }  // current 0-based site
  [[nodiscard]] int sites() const { return static_cast<int>(config_.prior_threats.size()); }
  [[nodiscard]] const SessionConfig& config() const { return config_; }
  [[nodiscard]] const WeightBelief& belief() const { return belief_; }
  [[nodiscard]] const TrustFit& trust_fit() const { return fit_; }
  [[nodiscard]] int successes() const { return successes_; }
  [[nodiscard]] int failures() const { return failures_; }
  [[nodiscard]] double initial_trust_report() const { return initial_report_; }
  [[nodiscard]] const Weights& robot_weights() const { return robot_weights_; }
  [[nodiscard]] double current_trust_estimate() const;

 private:
  SessionConfig config_;
  const Scenario& scenario_;
  WeightBelief belief_;
  Weights robot_weights_;
  TrustEstimator estimator_;
  TrustFit fit_;
  MdpSolver solver_;
  Phase phase_ = Phase::awaiting_prompt;
  int site_ = 0;
  int successes_ = 0, failures_ = 0;
  double initial_report_ = 0.0;
  double last_report_ = 0.0;
  Prompt prompt_;
  std::vector<double> stage_threats_;
  std::vector<double> world_spent_;
};

// The dependent measures of one mission (model.md §7).
struct MissionSummary {
  double average_trust = 0.0;  // mean of the post-site reports
  double end_trust = 0.0;      // last post-site report
  int agreements = 0;
  std::vector<double> world_spent;  // per objective
  double performance = 0.0;         // Σ_k pref_k·(100 − 100·spent_k / budget_k)
};
// preference: the pre-mission preference slider as weights (m entries summing to 1). Throws InvalidInput
// for no records or bad weights.
MissionSummary summarize(const Scenario& scenario, const std::vector<SiteRecord>& records,
                         std::span<const double> preference);

}  // namespace tava

#include "tava/core/session.hpp"

#include <cmath>

#include "tava/core/error.hpp"

namespace tava {

namespace {

const Scenario& checked_scenario(const SessionConfig& config) {
  if (!config.scenario) throw InvalidInput("session: no scenario");
  return *config.scenario;
}

const WeightBelief& checked_prior(const SessionConfig& config) {
  if (!config.prior) throw InvalidInput("session: no prior");
  const auto& grid = config.prior->grid();
  if (grid.num_objectives() != checked_scenario(config).num_objectives()) {
    throw InvalidInput("session: the prior has " + std::to_string(grid.num_objectives()) +
                       " objectives, the scenario " + std::to_string(config.scenario->num_objectives()));
  }
  if (std::abs(grid.step() - config.model.grid_step) > 1e-12) {
    throw InvalidInput("session: the prior's grid step " + format_value(grid.step()) + " differs from the model's " +
                       format_value(config.model.grid_step));
  }
  return *config.prior;
}

}  // namespace

Session::Session(SessionConfig config, double initial_trust_report)
    : config_(std::move(config)),
      scenario_(checked_scenario(config_)),
      belief_(checked_prior(config_)),
      estimator_(config_.model.trust),
      solver_(scenario_) {
  config_.model.validate();
  if (config_.prior_threats.empty()) throw InvalidInput("session: needs at least 1 site");
  for (double d : config_.prior_threats) require_in_range("prior threat", d, 0.0, 1.0);
  if (config_.strategy == Strategy::aligned && !config_.robot_weights) {
    throw InvalidInput("session: the aligned strategy needs the human's true weights as robot weights");
  }
  robot_weights_ = config_.robot_weights ? *config_.robot_weights : belief_.mean();
  scenario_.validate_weights("robot weights", robot_weights_);
  require_in_range("initial trust report", initial_trust_report, 0.0, 1.0);

  initial_report_ = initial_trust_report;
  last_report_ = initial_trust_report;
  estimator_.use_cache(config_.trust_fit_cache);
  estimator_.add_report(0, 0, initial_trust_report);
  fit_ = estimator_.fit(estimator_.initial_guess(initial_trust_report));
  stage_threats_.reserve(config_.prior_threats.size());
  world_spent_.assign(scenario_.num_objectives(), 0.0);
}

double Session::current_trust_estimate() const {
  return expected_trust(fit_.theta, successes_, failures_);
}

const Prompt& Session::prompt(double after_scan) {
  if (phase_ == Phase::finished) throw StateError("prompt: the mission is finished");
  require_in_range("after-scan threat level", after_scan, 0.0, 1.0);
  if (phase_ == Phase::awaiting_response) {
    if (after_scan != prompt_.after_scan) {
      throw StateError("prompt: site " + std::to_string(site_ + 1) + " was already prompted with after-scan " +
                       format_value(prompt_.after_scan));
    }
    return prompt_;
  }
  const auto tr = traits(config_.strategy);
  const Weights estimate = tr.models_with_estimate || tr.optimizes_estimate ? belief_.mean() : robot_weights_;
  const Weights& model_weights = tr.models_with_estimate ? estimate : robot_weights_;
  const Weights& optimized = tr.optimizes_estimate ? estimate : robot_weights_;

  stage_threats_.assign(config_.prior_threats.begin() + site_, config_.prior_threats.end());
  stage_threats_[0] = after_scan;
  MdpProblem problem{
      stage_threats_,          fit_.theta,          successes_,         failures_, optimized, model_weights,
      config_.model.behaviour, config_.model.kappa, config_.model.gamma};
  MdpSolution solution = solver_.solve(problem);

  prompt_ = Prompt{site_, after_scan, solution.recommendation, std::move(solution.q), solution.trust, optimized};
  phase_ = Phase::awaiting_response;
  return prompt_;
}

SiteRecord Session::submit(const Response& response) {
  if (phase_ != Phase::awaiting_response) {
    throw StateError(phase_ == Phase::finished
                         ? "submit: the mission is finished"
                         : "submit: site " + std::to_string(site_ + 1) + " has not been prompted");
  }
  scenario_.validate_action("action", response.action);
  if (response.threat != 0 && response.threat != 1) {
    throw InvalidInput("threat: " + std::to_string(response.threat) + " is outside [0, 1]");
  }
  require_in_range("trust report", response.trust_report, 0.0, 1.0);

  const auto tr = traits(config_.strategy);
  SiteRecord record;
  record.site = site_;
  record.prior_threat = config_.prior_threats[site_];
  record.after_scan = prompt_.after_scan;
  record.threat = response.threat;
  record.recommendation = prompt_.recommendation;
  record.action = response.action;
  record.agreed = response.action == prompt_.recommendation;
  record.trust_report = response.trust_report;

  // 1. IRL update with the trust the human had when choosing.
  if (tr.updates_belief) {
    const double trust =
        config_.model.irl_trust == IrlTrust::last_report ? estimator_.clip(last_report_) : prompt_.trust_estimate;
    record.belief_updated = belief_.update(scenario_, config_.model.behaviour, config_.model.kappa,
                                           prompt_.recommendation, response.action, trust, prompt_.after_scan);
  }
  record.weight_estimate = belief_.mean();

  // 2. Performance p_i with the weights the strategy believes in, then the refit of θ.
  const Weights& believed = tr.models_with_estimate ? record.weight_estimate : robot_weights_;
  record.success = recommendation_succeeded(scenario_, believed, response.threat, prompt_.recommendation);
  (record.success ? successes_ : failures_) += 1;
  estimator_.add_report(successes_, failures_, response.trust_report);
  fit_ = estimator_.fit(fit_.theta);
  record.fit = fit_;
  record.trust_estimate = current_trust_estimate();

  scenario_.spend(world_spent_, response.threat, response.action);
  record.world_spent = world_spent_;

  last_report_ = response.trust_report;
  ++site_;
  phase_ = site_ == sites() ? Phase::finished : Phase::awaiting_prompt;
  return record;
}

MissionSummary summarize(const Scenario& scenario, const std::vector<SiteRecord>& records,
                         std::span<const double> preference) {
  if (records.empty()) throw InvalidInput("mission summary: no sites");
  scenario.validate_weights("preference", preference);
  MissionSummary summary;
  double sum = 0.0;
  for (const auto& r : records) {
    sum += r.trust_report;
    summary.agreements += r.agreed;
  }
  summary.average_trust = sum / static_cast<double>(records.size());
  summary.end_trust = records.back().trust_report;
  summary.world_spent = records.back().world_spent;
  for (int k = 0; k < scenario.num_objectives(); ++k) {
    summary.performance += preference[k] * (100.0 - 100.0 * summary.world_spent[k] / scenario.objectives()[k].budget);
  }
  return summary;
}

}  // namespace tava

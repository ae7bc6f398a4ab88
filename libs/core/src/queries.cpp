#include "tava/core/queries.hpp"

#include <algorithm>
#include <string>

namespace tava {

namespace {

void require_count(const std::string& what, long value, long lo, long hi) {
  if (value < lo || value > hi) {
    throw InvalidInput(what + ": " + std::to_string(value) + " is outside [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
  }
}

// An action of the scenario: "must be 0 or 1" for two actions, as the paper's queries always said.
void require_action(const Scenario& scenario, const std::string& what, int value) {
  if (scenario.num_actions() == 2 && value != 0 && value != 1) {
    throw InvalidInput(what + ": " + std::to_string(value) + " must be 0 or 1");
  }
  scenario.validate_action(what, value);
}

}  // namespace

Scenario search_and_threat_with_costs(double health_cost, double time_cost) {
  require_in_range("health_cost", health_cost, query_range::cost);
  require_in_range("time_cost", time_cost, query_range::cost);
  SearchThreatCosts costs;
  costs.health_cost = health_cost;
  costs.time_cost = time_cost;
  return search_and_threat(costs);
}

void SiteQuery::validate() const {
  require_count("sites_left", sites_left, query_range::sites_left_lo, query_range::sites_left_hi);
  require_in_range("after_scan", after_scan, query_range::unit);
  require_in_range("prior_threat", prior_threat, query_range::unit);
  require_in_range("robot_health_weight", robot_health_weight, query_range::unit);
  if (model_health_weight) require_in_range("model_health_weight", *model_health_weight, query_range::unit);
  require_in_range("theta.alpha0", theta.alpha0, query_range::theta_shape);
  require_in_range("theta.beta0", theta.beta0, query_range::theta_shape);
  require_in_range("theta.v_s", theta.v_s, query_range::theta_rate);
  require_in_range("theta.v_f", theta.v_f, query_range::theta_rate);
  require_count("successes", successes, query_range::count_lo, query_range::count_hi);
  require_count("failures", failures, query_range::count_lo, query_range::count_hi);
}

MdpSolution solve_site(const Scenario& scenario, const ModelConfig& model, const SiteQuery& query) {
  query.validate();
  model.validate();
  if (!query.robot_weights && scenario.num_objectives() != 2) {
    throw InvalidInput("robot_weights: required for a scenario of " + std::to_string(scenario.num_objectives()) +
                       " objectives (a health weight serves 2)");
  }
  std::vector<double> threats(static_cast<std::size_t>(query.sites_left), query.prior_threat);
  threats[0] = query.after_scan;
  const double wr = query.robot_health_weight, wm = query.model_health_weight.value_or(wr);
  const Weights robot = query.robot_weights.value_or(Weights{wr, 1.0 - wr});
  const Weights modelled =
      query.model_weights.value_or(query.robot_weights && !query.model_health_weight ? robot : Weights{wm, 1.0 - wm});
  scenario.validate_weights("robot_weights", robot);
  scenario.validate_weights("model_weights", modelled);
  MdpSolver solver(scenario);
  return solver.solve({threats, query.theta, query.successes, query.failures, robot, modelled, model.behaviour,
                       model.kappa, model.gamma});
}

bool observe_choice(WeightBelief& belief, const Scenario& scenario, const ModelConfig& model,
                    const ChoiceObservation& o, const std::string& what) {
  require_action(scenario, what + " recommendation", o.recommendation);
  require_action(scenario, what + " action", o.action);
  require_in_range(what + " trust", o.trust, query_range::unit);
  require_in_range(what + " after_scan", o.after_scan, query_range::unit);
  const double trust = std::clamp(o.trust, model.trust.report_floor, model.trust.report_ceiling);
  return belief.update(scenario, model.behaviour, model.kappa, o.recommendation, o.action, trust, o.after_scan);
}

TrustReportsFit fit_trust_reports(const TrustFitOptions& options, double initial,
                                  std::span<const TrustReport> reports) {
  require_in_range("initial", initial, query_range::unit);
  TrustEstimator estimator(options);
  estimator.add_report(0, 0, initial);
  TrustReportsFit out;
  int site = 0;
  for (const auto& r : reports) {
    const std::string name = "reports site " + std::to_string(++site);
    if (r.performance != 0 && r.performance != 1) {
      throw InvalidInput(name + " performance: " + std::to_string(r.performance) + " is outside [0, 1]");
    }
    require_in_range(name + " trust", r.trust, query_range::unit);
    (r.performance ? out.successes : out.failures) += 1;
    estimator.add_report(out.successes, out.failures, r.trust);
  }
  out.start = estimator.initial_guess(initial);
  out.fit = estimator.fit(out.start);
  return out;
}

}  // namespace tava

// `tava solve`, `tava irl`, `tava fit-trust`: command-line access to the pieces of the core model.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "tava/core/error.hpp"
#include "tava/core/irl.hpp"
#include "tava/core/mdp.hpp"
#include "tava/core/queries.hpp"
#include "tava/core/trust.hpp"
#include "tava/study/prior_file.hpp"
#include "tava/study/study.hpp"

namespace tava::cli {

namespace {

std::string fixed(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

TrustParams parse_theta(const std::string& text) {
  const auto parts = split(text, ',');
  if (parts.size() != 4) {
    throw InvalidInput("--theta: '" + text + "' has " + std::to_string(parts.size()) +
                       " values, expected 4: alpha0,beta0,v_s,v_f");
  }
  const auto shape = query_range::theta_shape, rate = query_range::theta_rate;
  return {parse_number("--theta alpha0", parts[0], shape.lo, shape.hi),
          parse_number("--theta beta0", parts[1], shape.lo, shape.hi),
          parse_number("--theta v_s", parts[2], rate.lo, rate.hi),
          parse_number("--theta v_f", parts[3], rate.lo, rate.hi)};
}

// "0.5,0.3,0.2": weights in the scenario's objective order (checked on its simplex by the query).
Weights parse_weights(const std::string& option, const std::string& text) {
  Weights w;
  for (const auto& part : split(text, ',')) w.push_back(parse_number(option, part, 0.0, 1.0));
  return w;
}

nlohmann::json theta_json(const TrustParams& t) {
  return {{"alpha0", t.alpha0}, {"beta0", t.beta0}, {"v_s", t.v_s}, {"v_f", t.v_f}};
}

}  // namespace

void add_solve_command(CLI::App& app) {
  struct Options {
    std::string sites_left = "40", after_scan, prior_threat = "0.575", robot_weight = "0.5", model_weight, theta;
    std::string robot_weights, model_weights;
    std::string successes = "0", failures = "0";
    ModelOptions model;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("solve", "recommend for one site: solve the trust-aware MDP over the remaining sites");
  cmd->add_option("--sites-left", opt->sites_left, "K, sites left including this one")->capture_default_str();
  cmd->add_option("--after-scan", opt->after_scan, "s, the drone's after-scan threat level at this site, [0, 1]")
      ->required();
  cmd->add_option("--prior-threat", opt->prior_threat, "d, the prior threat level of the later sites, [0, 1]")
      ->capture_default_str();
  cmd->add_option("--robot-health-weight", opt->robot_weight, "w^r_health, the weight the MDP optimizes, [0, 1]")
      ->capture_default_str();
  cmd->add_option("--model-health-weight", opt->model_weight,
                  "the human's health weight in the behaviour model (default: the robot's)");
  cmd->add_option("--robot-weights", opt->robot_weights,
                  "W1,W2,...: the robot's weights over the task's objectives (summing to 1), instead of "
                  "--robot-health-weight; required with a --study of more than 2 objectives");
  cmd->add_option("--model-weights", opt->model_weights,
                  "W1,W2,...: the human's weights in the behaviour model (default: the robot's)");
  cmd->add_option("--theta", opt->theta, "trust parameters A0,B0,VS,VF (alpha0, beta0, v_s, v_f)")->required();
  cmd->add_option("--successes", opt->successes, "the robot's successes so far")->capture_default_str();
  cmd->add_option("--failures", opt->failures, "the robot's failures so far")->capture_default_str();
  opt->model.add_to(*cmd, true);
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt] {
    namespace r = query_range;
    SiteQuery q;
    q.sites_left = static_cast<int>(parse_integer("--sites-left", opt->sites_left, r::sites_left_lo, r::sites_left_hi));
    q.after_scan = parse_number("--after-scan", opt->after_scan, r::unit.lo, r::unit.hi);
    q.prior_threat = parse_number("--prior-threat", opt->prior_threat, r::unit.lo, r::unit.hi);
    q.robot_health_weight = parse_number("--robot-health-weight", opt->robot_weight, r::unit.lo, r::unit.hi);
    if (!opt->model_weight.empty()) {
      q.model_health_weight = parse_number("--model-health-weight", opt->model_weight, r::unit.lo, r::unit.hi);
    }
    if (!opt->robot_weights.empty()) q.robot_weights = parse_weights("--robot-weights", opt->robot_weights);
    if (!opt->model_weights.empty()) q.model_weights = parse_weights("--model-weights", opt->model_weights);
    q.theta = parse_theta(opt->theta);
    q.successes = static_cast<int>(parse_integer("--successes", opt->successes, r::count_lo, r::count_hi));
    q.failures = static_cast<int>(parse_integer("--failures", opt->failures, r::count_lo, r::count_hi));
    const ModelConfig config = opt->model.config();
    const Scenario scenario = opt->model.scenario();
    if (!q.robot_weights && scenario.num_objectives() != 2) {
      throw InvalidInput("--robot-weights: required for the " + std::to_string(scenario.num_objectives()) +
                         " objectives of --study " + opt->model.study);
    }
    const MdpSolution sol = solve_site(scenario, config, q);
    const auto k = q.sites_left;
    const double s = q.after_scan, d = q.prior_threat, wr = q.robot_health_weight;
    const double wm = q.model_health_weight.value_or(wr);
    const TrustParams& theta = q.theta;
    const auto successes = q.successes, failures = q.failures;
    nlohmann::json doc = {
        {"recommendation", sol.recommendation},
        {"action", scenario.actions()[sol.recommendation]},
        {"q", sol.q},
        {"trust", sol.trust},
        {"parameters",
         {{"sites_left", k},
          {"after_scan", s},
          {"prior_threat", d},
          {"robot_health_weight", wr},
          {"model_health_weight", wm},
          {"robot_weights", q.robot_weights.value_or(Weights{wr, 1.0 - wr})},
          {"model_weights", q.model_weights.value_or(
                                q.robot_weights && !q.model_health_weight ? *q.robot_weights : Weights{wm, 1.0 - wm})},
          {"theta", theta_json(theta)},
          {"successes", successes},
          {"failures", failures},
          {"model", opt->model.echo()}}}};
    emit(opt->json, doc, [&] {
      std::cout << "recommendation: " << sol.recommendation << " (" << scenario.actions()[sol.recommendation] << ")\n";
      for (int a = 0; a < scenario.num_actions(); ++a) {
        std::cout << "  Q(" << scenario.actions()[a] << ") = " << fixed(sol.q[a], 6) << '\n';
      }
      std::cout << "trust (Beta mean): " << fixed(sol.trust) << "\n"
                << "look-ahead: " << k << " sites, after-scan " << s << ", later prior threat " << d << '\n';
    });
  });
}

void add_irl_command(CLI::App& app) {
  struct Options {
    std::string step = "0.05", prior = "uniform";
    std::vector<std::string> observations;
    ModelOptions model;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("irl", "Bayesian IRL: the posterior over the human's health weight after observed choices");
  cmd->add_option("--step", opt->step, "grid step over the weight simplex; must divide 1")->capture_default_str();
  cmd->add_option("--prior", opt->prior, "uniform, informed, or a prior file (JSON)")->capture_default_str();
  cmd->add_option("--observe", opt->observations,
                  "REC,ACT,TRUST,AFTER_SCAN: recommendation and action (0/1; 0..n-1 of a --study's actions), trust "
                  "[0, 1] and after-scan "
                  "level [0, 1]; repeat in order")
      ->take_all();
  opt->model.add_to(*cmd, false);
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt] {
    const double step = parse_number("--step", opt->step, model_range::grid_step.lo, model_range::grid_step.hi);
    const ModelConfig config = opt->model.config();
    const Scenario scenario = opt->model.scenario();
    std::shared_ptr<const WeightGrid> grid;
    try {
      grid = std::make_shared<const WeightGrid>(scenario.num_objectives(), step);
    } catch (const InvalidInput& e) {
      throw InvalidInput("--step: " + std::string(e.what()));
    }
    WeightBelief belief = study::make_prior(opt->prior, scenario, grid);
    nlohmann::json observed = nlohmann::json::array();
    int index = 0;
    for (const auto& text : opt->observations) {
      const std::string name = "--observe #" + std::to_string(++index);
      const auto parts = split(text, ',');
      if (parts.size() != 4) {
        throw InvalidInput(name + ": '" + text + "' has " + std::to_string(parts.size()) +
                           " values, expected 4: REC,ACT,TRUST,AFTER_SCAN");
      }
      const auto action = [&](const std::string& what, const std::string& value) {
        const long x = parse_integer(name + " " + what, value, -1000000, 1000000);
        if (x < 0 || x >= scenario.num_actions()) {
          throw InvalidInput(name + " " + what + ": " + value +
                             (scenario.num_actions() == 2
                                  ? " must be 0 or 1"
                                  : " is not an action (0.." + std::to_string(scenario.num_actions() - 1) + ")"));
        }
        return static_cast<int>(x);
      };
      const ChoiceObservation o{action("REC", parts[0]), action("ACT", parts[1]),
                                parse_number(name + " TRUST", parts[2], 0.0, 1.0),
                                parse_number(name + " AFTER_SCAN", parts[3], 0.0, 1.0)};
      const bool updated = observe_choice(belief, scenario, config, o, name);
      observed.push_back({{"recommendation", o.recommendation},
                          {"action", o.action},
                          {"trust", o.trust},
                          {"after_scan", o.after_scan},
                          {"updated", updated}});
    }
    std::vector<double> health;
    std::vector<Weights> points;
    for (std::size_t i = 0; i < grid->size(); ++i) {
      health.push_back(grid->point(i)[0]);
      points.emplace_back(grid->point(i).begin(), grid->point(i).end());
    }
    std::vector<std::string> objectives;
    for (const auto& o : scenario.objectives()) objectives.push_back(o.name);
    const Weights mean = belief.mean();
    auto params = opt->model.echo();
    params.erase("gamma");
    const TrustFitOptions clip;
    nlohmann::json doc = {
        {"posterior_mean_weights", mean},
        {"objectives", objectives},
        {"grid_weights", points},
        {"posterior", std::vector<double>(belief.probabilities().begin(), belief.probabilities().end())},
        {"observations", observed},
        {"parameters",
         {{"step", step},
          {"prior", opt->prior},
          {"model", params},
          {"trust_clip", {clip.report_floor, clip.report_ceiling}}}}};
    if (scenario.num_objectives() == 2) {  // the paper's keys: over the first (health) weight
      doc["posterior_mean"] = mean[0];
      doc["grid"] = health;
    }
    emit(opt->json, doc, [&] {
      if (scenario.num_objectives() != 2) {
        std::cout << "posterior mean weights:";
        for (std::size_t k = 0; k < objectives.size(); ++k) std::cout << ' ' << objectives[k] << ' ' << fixed(mean[k]);
        std::cout << "\nafter " << opt->observations.size() << " observation(s), prior " << opt->prior << ", step "
                  << step << ", " << grid->size() << " grid points\n";
        return;
      }
      std::cout << "posterior mean health weight: " << fixed(mean[0]) << " (time " << fixed(mean[1]) << ")\n"
                << "after " << opt->observations.size() << " observation(s), prior " << opt->prior << ", step " << step
                << "\n";
      for (std::size_t i = 0; i < grid->size(); ++i) {
        const double p = belief.probabilities()[i];
        std::cout << "  w_health " << fixed(health[i], 2) << "  " << fixed(p, 5) << "  "
                  << std::string(static_cast<std::size_t>(std::lround(p * 200)), '#') << '\n';
      }
    });
  });
}

void add_fit_trust_command(CLI::App& app) {
  struct Options {
    std::string initial, reports, estimation = "mle";
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("fit-trust", "fit the Beta trust parameters to trust reports (bounded maximum likelihood)");
  cmd->add_option("--initial", opt->initial, "T0, the pre-mission trust report, [0, 1]")->required();
  cmd->add_option("--reports", opt->reports,
                  "P1:T1,P2:T2,...: per site the robot's performance (0/1) and the trust report after it, [0, 1]");
  cmd->add_option("--estimation", opt->estimation,
                  "mle (maximum likelihood) or map (maximum a posteriori with a Gamma prior per parameter fitted "
                  "to the 45 participants of Bhat et al. 2022)")
      ->capture_default_str();
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt] {
    const double t0 = parse_number("--initial", opt->initial, 0.0, 1.0);
    TrustFitOptions fit_options;
    if (opt->estimation == "map") {
      fit_options.estimation = TrustEstimation::maximum_a_posteriori;
      fit_options.prior = fit_population_prior(
          study::load_trust_population(study::Population{}, fit_options.bounds).members, fit_options.bounds);
    } else if (opt->estimation != "mle") {
      throw InvalidInput("--estimation: '" + opt->estimation + "' is not 'mle' or 'map'");
    }
    std::vector<TrustReport> reports;
    if (!opt->reports.empty()) {
      for (const auto& item : split(opt->reports, ',')) {
        const auto parts = split(item, ':');
        const std::string name = "--reports site " + std::to_string(reports.size() + 1);
        if (parts.size() != 2) throw InvalidInput(name + ": '" + item + "' is not of the form P:T (e.g. 1:0.72)");
        const auto p = parse_integer(name + " performance", parts[0], 0, 1);
        const double t = parse_number(name + " trust", parts[1], 0.0, 1.0);
        reports.push_back({static_cast<int>(p), t});
      }
    }
    const TrustReportsFit result = fit_trust_reports(fit_options, t0, reports);
    const TrustFit& fit = result.fit;
    const TrustParams& start = result.start;
    const int successes = result.successes, failures = result.failures, site = static_cast<int>(reports.size());
    const TrustFitOptions& o = fit_options;
    nlohmann::json doc = {{"alpha0", fit.theta.alpha0},
                          {"beta0", fit.theta.beta0},
                          {"v_s", fit.theta.v_s},
                          {"v_f", fit.theta.v_f},
                          {"log_likelihood", fit.log_likelihood},
                          {"log_posterior", fit.log_posterior},
                          {"iterations", fit.iterations},
                          {"converged", fit.converged},
                          {"projected_gradient_norm", fit.projected_gradient_norm},
                          {"parameters",
                           {{"initial", t0},
                            {"sites", site},
                            {"successes", successes},
                            {"failures", failures},
                            {"estimation", std::string(to_string(o.estimation))},
                            {"bounds",
                             {{"alpha0_beta0", {o.bounds.shape_lo, o.bounds.shape_hi}},
                              {"v_s_v_f", {o.bounds.rate_lo, o.bounds.rate_hi}}}},
                            {"report_clip", {o.report_floor, o.report_ceiling}},
                            {"start", theta_json(start)},
                            {"gradient_tolerance", o.gradient_tolerance}}}};
    emit(opt->json, doc, [&] {
      std::cout << "alpha0 " << fixed(fit.theta.alpha0) << "  beta0 " << fixed(fit.theta.beta0) << "  v_s "
                << fixed(fit.theta.v_s) << "  v_f " << fixed(fit.theta.v_f) << '\n'
                << "log-likelihood " << fixed(fit.log_likelihood, 6) << " over " << site + 1 << " report(s); "
                << (fit.converged ? "converged" : "NOT converged") << " after " << fit.iterations
                << " evaluations (projected gradient " << fit.projected_gradient_norm << ")\n"
                << "estimation: "
                << (o.estimation == TrustEstimation::maximum_likelihood
                        ? "maximum likelihood"
                        : "maximum a posteriori (Gamma prior fitted to Bhat et al. 2022), log-posterior " +
                              fixed(fit.log_posterior, 6))
                << '\n';
    });
  });
}

}  // namespace tava::cli

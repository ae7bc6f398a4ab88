// The Session state machine and the three strategies (model.md §6), the records, summarize() (§7),
// and a 3-objective, 3-action scenario end to end.
#include "tava/core/session.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>

#include "reference.hpp"
#include "tava/core/layout.hpp"
#include "tava/sim/participant.hpp"

namespace tava {
namespace {

using BM = BehaviourModel;

SessionConfig make_config(Strategy strategy, int sites, std::shared_ptr<const Scenario> scenario = nullptr,
                          double step = 0.05) {
  SessionConfig c;
  c.scenario = scenario ? scenario : std::make_shared<const Scenario>(search_and_threat());
  c.strategy = strategy;
  c.model.grid_step = step;
  auto grid = std::make_shared<const WeightGrid>(c.scenario->num_objectives(), step);
  if (c.scenario->num_objectives() == 2) {
    c.prior = std::make_shared<const WeightBelief>(WeightBelief::dirichlet(grid, kInformedPriorConcentration));
  } else {
    c.prior = std::make_shared<const WeightBelief>(WeightBelief::uniform(grid));
  }
  c.prior_threats.assign(sites, 0.575);
  return c;
}

std::vector<double> probs(const WeightBelief& b) {
  return {b.probabilities().begin(), b.probabilities().end()};
}

// Realized performance p_j by model.md §3 (ties count as success), with the reference reward.
bool ref_success(const Scenario& sc, const Weights& w, int outcome, int rec) {
  for (int a = 0; a < sc.num_actions(); ++a)
    if (test::ref_reward(sc, w, outcome, a) > test::ref_reward(sc, w, outcome, rec)) return false;
  return true;
}

void expect_weights_near(const Weights& a, const Weights& b, double tol, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], tol) << what << " [" << k << "]";
}

TEST(Session, StateMachine) {
  Session s(make_config(Strategy::adaptive_learner, 3), 0.6);
  EXPECT_EQ(s.phase(), Session::Phase::awaiting_prompt);
  EXPECT_EQ(s.sites(), 3);
  EXPECT_THROW(s.submit({0, 0, 0.5}), StateError);  // submit before prompt
  const Prompt& p = s.prompt(0.2);
  EXPECT_EQ(s.phase(), Session::Phase::awaiting_response);
  const int rec = p.recommendation;
  const std::vector<double> q = p.q;
  const Prompt& again = s.prompt(0.2);  // same scan: the same prompt
  EXPECT_EQ(again.recommendation, rec);
  EXPECT_EQ(again.q, q);
  EXPECT_EQ(again.site, 0);
  EXPECT_THROW(s.prompt(0.3), StateError);  // another scan for the same site
  EXPECT_EQ(s.phase(), Session::Phase::awaiting_response);
  const SiteRecord r0 = s.submit({1, 0, 0.5});
  EXPECT_EQ(r0.site, 0);
  EXPECT_EQ(s.site(), 1);
  EXPECT_EQ(s.phase(), Session::Phase::awaiting_prompt);
  EXPECT_THROW(s.submit({1, 0, 0.5}), StateError);  // submitted twice
  s.prompt(0.9);
  s.submit({1, 1, 0.6});
  EXPECT_FALSE(s.finished());
  EXPECT_EQ(s.prompt(0.1).site, 2);
  s.submit({0, 0, 0.7});
  EXPECT_TRUE(s.finished());
  EXPECT_EQ(s.phase(), Session::Phase::finished);
  EXPECT_THROW(s.prompt(0.1), StateError);
  EXPECT_THROW(s.submit({0, 0, 0.7}), StateError);
  EXPECT_EQ(s.successes() + s.failures(), 3);
}

TEST(Session, InitialFitUsesThePreMissionReport) {
  Session s(make_config(Strategy::non_learner, 2), 0.7);
  EXPECT_EQ(s.initial_trust_report(), 0.7);
  EXPECT_TRUE(s.trust_fit().converged);
  // One report: the fit maximizes log BetaPDF(0.7; α0, β0) alone; it is at least the initial guess's value.
  TrustEstimator e;
  e.add_report(0, 0, 0.7);
  EXPECT_GE(s.trust_fit().log_likelihood, e.log_likelihood(e.initial_guess(0.7)) - 1e-12);
  EXPECT_NEAR(s.current_trust_estimate(), expected_trust(s.trust_fit().theta, 0, 0), 1e-15);
  EXPECT_EQ(s.successes(), 0);
  EXPECT_EQ(s.failures(), 0);
}

TEST(Session, InvalidInputsNameTheField) {
  {
    Session s(make_config(Strategy::adaptive_learner, 2), 0.6);
    EXPECT_INVALID_INPUT(s.prompt(1.2), "after-scan", "1.2", "[0, 1]");
    EXPECT_INVALID_INPUT(s.prompt(std::nan("")), "after-scan", "nan");
    EXPECT_EQ(s.phase(), Session::Phase::awaiting_prompt);
    s.prompt(0.4);
    EXPECT_INVALID_INPUT(s.submit({2, 0, 0.5}), "action", "2", "[0, 1]");
    EXPECT_INVALID_INPUT(s.submit({-1, 0, 0.5}), "action", "-1");
    EXPECT_INVALID_INPUT(s.submit({0, 2, 0.5}), "threat", "2", "[0, 1]");
    EXPECT_INVALID_INPUT(s.submit({0, 0, 1.5}), "trust report", "1.5", "[0, 1]");
    EXPECT_INVALID_INPUT(s.submit({0, 0, -0.1}), "trust report", "-0.1");
    EXPECT_INVALID_INPUT(s.submit({0, 0, std::nan("")}), "trust report", "nan");
    // Nothing happened: the prompt is still open and the belief untouched.
    EXPECT_EQ(s.phase(), Session::Phase::awaiting_response);
    EXPECT_EQ(s.site(), 0);
    EXPECT_EQ(probs(s.belief()), probs(*s.config().prior));
    EXPECT_NO_THROW(s.submit({0, 0, 0.5}));
  }
  EXPECT_INVALID_INPUT(Session(make_config(Strategy::adaptive_learner, 2), -0.1), "initial trust report", "-0.1");
  EXPECT_INVALID_INPUT(Session(make_config(Strategy::adaptive_learner, 2), 1.1), "initial trust report", "1.1");
  auto c = make_config(Strategy::adaptive_learner, 2);
  c.robot_weights = Weights{1.2, -0.2};
  EXPECT_INVALID_INPUT(Session(c, 0.5), "robot weights", "1.2");
  c.robot_weights = Weights{0.5, 0.6};
  EXPECT_INVALID_INPUT(Session(c, 0.5), "robot weights", "sum");
  c = make_config(Strategy::adaptive_learner, 2);
  c.prior_threats = {0.5, 1.5};
  EXPECT_INVALID_INPUT(Session(c, 0.5), "prior threat", "1.5");
  c.prior_threats = {};
  EXPECT_INVALID_INPUT(Session(c, 0.5), "site");
  c = make_config(Strategy::adaptive_learner, 2);
  c.model.kappa = -1;
  EXPECT_INVALID_INPUT(Session(c, 0.5), "kappa", "-1");
  c = make_config(Strategy::adaptive_learner, 2);
  c.model.gamma = 1.5;
  EXPECT_INVALID_INPUT(Session(c, 0.5), "gamma", "1.5", "[0, 1]");
  c = make_config(Strategy::adaptive_learner, 2);
  c.model.grid_step = 0.1;  // the prior's grid has step 0.05
  EXPECT_INVALID_INPUT(Session(c, 0.5), "grid step", "0.05", "0.1");
  c = make_config(Strategy::aligned, 2);
  EXPECT_INVALID_INPUT(Session(c, 0.5), "aligned");
  c = make_config(Strategy::adaptive_learner, 2);
  c.prior = nullptr;
  EXPECT_INVALID_INPUT(Session(c, 0.5), "prior");
  c = make_config(Strategy::adaptive_learner, 2);
  c.scenario = nullptr;
  EXPECT_INVALID_INPUT(Session(c, 0.5), "scenario");
  c = make_config(Strategy::adaptive_learner, 2);
  c.prior =
      make_config(Strategy::adaptive_learner, 2, std::make_shared<const Scenario>(test::three_by_three()), 0.05).prior;
  EXPECT_INVALID_INPUT(Session(c, 0.5), "objectives");
}

// Drives a Session with a simulated participant and checks every prompt and record against model.md §6.
struct StrategyRun {
  std::vector<Prompt> prompts;
  std::vector<SiteRecord> records;
  std::vector<std::vector<double>> beliefs;  // before each site, then after the last
};

StrategyRun drive_and_check(SessionConfig config, std::uint64_t seed, const Weights& human_weights) {
  StrategyRun run;
  const auto scenario = config.scenario;
  const Scenario& sc = *scenario;
  const auto tr = traits(config.strategy);
  const bool learns =
      config.strategy == Strategy::non_adaptive_learner || config.strategy == Strategy::adaptive_learner;
  EXPECT_EQ(tr.updates_belief, learns);

  LayoutOptions lo;
  lo.sites = static_cast<int>(config.prior_threats.size());
  const MissionLayout layout = generate_layout(seed, lo);
  sim::Participant human;
  human.theta = {30, 15, 8, 20};
  human.weights = human_weights;
  Rng rng = Rng::derive(seed, {1});
  double trust = sim::draw_trust(human, 0, 0, rng);
  const double initial = sim::slider_report(human, trust);

  const Weights robot = config.robot_weights ? *config.robot_weights : config.prior->mean();
  Session session(config, initial);
  expect_weights_near(session.robot_weights(), robot, 1e-15, "robot weights");
  MdpSolver solver(sc);
  TrustEstimator shadow(config.model.trust);  // an independent estimator fed with the same reports
  shadow.add_report(0, 0, initial);
  double last_report = initial;
  int S = 0, F = 0, hs = 0, hf = 0;
  std::vector<double> spent(sc.num_objectives(), 0.0);

  for (int i = 0; i < layout.sites(); ++i) {
    SCOPED_TRACE(std::string(to_string(config.strategy)) + " seed " + std::to_string(seed) + " site " +
                 std::to_string(i));
    const WeightBelief before = session.belief();
    run.beliefs.push_back(probs(before));
    const Weights mean = before.mean();
    const TrustParams theta = session.trust_fit().theta;
    EXPECT_EQ(session.successes(), S);
    EXPECT_EQ(session.failures(), F);

    const double s = layout.after_scan[i];
    const Prompt p = session.prompt(s);
    run.prompts.push_back(p);
    // The weights the MDP optimizes and the weights of the behaviour model, per the table of §6.
    const Weights optimized = config.strategy == Strategy::adaptive_learner ? mean : robot;
    const Weights modelled = learns ? mean : robot;
    expect_weights_near(p.optimized_weights, optimized, 1e-15, "optimized weights");
    std::vector<double> threats(config.prior_threats.begin() + i, config.prior_threats.end());
    threats[0] = s;
    const MdpSolution expected = solver.solve(
        {threats, theta, S, F, optimized, modelled, config.model.behaviour, config.model.kappa, config.model.gamma});
    EXPECT_EQ(p.recommendation, expected.recommendation);
    EXPECT_EQ(p.q.size(), expected.q.size());
    for (std::size_t a = 0; a < std::min(p.q.size(), expected.q.size()); ++a) EXPECT_NEAR(p.q[a], expected.q[a], 1e-12);
    EXPECT_NEAR(p.trust_estimate, expected_trust(theta, S, F), 1e-15);
    EXPECT_EQ(p.site, i);
    EXPECT_EQ(p.after_scan, s);

    const int action = sim::choose_action(sc, human, p.recommendation, trust, s, rng);
    (ref_success(sc, human.weights, layout.threat[i], p.recommendation) ? hs : hf) += 1;
    trust = sim::draw_trust(human, hs, hf, rng);
    const double report = sim::slider_report(human, trust);
    const SiteRecord r = session.submit({action, layout.threat[i], report});
    run.records.push_back(r);

    // Record fields.
    EXPECT_EQ(r.site, i);
    EXPECT_EQ(r.prior_threat, config.prior_threats[i]);
    EXPECT_EQ(r.after_scan, s);
    EXPECT_EQ(r.threat, layout.threat[i]);
    EXPECT_EQ(r.recommendation, p.recommendation);
    EXPECT_EQ(r.action, action);
    EXPECT_EQ(r.agreed, action == p.recommendation);
    EXPECT_EQ(r.trust_report, report);

    // The belief: the IRL update with the last report before the choice (clipped like every report),
    // or no update at all.
    WeightBelief manual = before;
    if (learns) {
      const double t =
          config.model.irl_trust == IrlTrust::last_report ? std::clamp(last_report, 0.01, 0.99) : p.trust_estimate;
      const bool ok = manual.update(sc, config.model.behaviour, config.model.kappa, p.recommendation, action, t, s);
      EXPECT_EQ(r.belief_updated, ok);
    } else {
      EXPECT_FALSE(r.belief_updated);
    }
    const auto now = probs(session.belief());
    const auto want = probs(manual);
    EXPECT_EQ(now.size(), want.size());
    for (std::size_t k = 0; k < std::min(now.size(), want.size()); ++k) EXPECT_NEAR(now[k], want[k], 1e-14);
    if (!learns) {
      EXPECT_EQ(now, probs(*config.prior));  // never changes
    }
    expect_weights_near(r.weight_estimate, session.belief().mean(), 1e-15, "weight estimate");

    // p_i with the weights the strategy believes in: ŵ after this site's update, or w^r.
    const Weights believed = learns ? r.weight_estimate : robot;
    EXPECT_EQ(r.success, ref_success(sc, believed, r.threat, r.recommendation));
    (r.success ? S : F) += 1;

    // θ refit and the trust estimate: the Beta mean with the refitted θ and the updated counts.
    shadow.add_report(S, F, report);
    EXPECT_TRUE(r.fit.converged);
    EXPECT_NEAR(r.fit.log_likelihood, shadow.log_likelihood(r.fit.theta), 1e-9);
    const TrustFit independent = shadow.fit(shadow.initial_guess(initial));
    EXPECT_GE(r.fit.log_likelihood, independent.log_likelihood - 1e-7);
    const double a = r.fit.theta.alpha0 + r.fit.theta.v_s * S, b = r.fit.theta.beta0 + r.fit.theta.v_f * F;
    EXPECT_NEAR(r.trust_estimate, a / (a + b), 1e-14);
    EXPECT_EQ(session.trust_fit().theta.alpha0, r.fit.theta.alpha0);

    for (int k = 0; k < sc.num_objectives(); ++k) spent[k] += sc.objectives()[k].world_cost[r.threat][action];
    EXPECT_EQ(r.world_spent.size(), spent.size());
    for (int k = 0; k < sc.num_objectives() && k < static_cast<int>(r.world_spent.size()); ++k)
      EXPECT_NEAR(r.world_spent[k], spent[k], 1e-9);
    last_report = report;
  }
  EXPECT_TRUE(session.finished());
  run.beliefs.push_back(probs(session.belief()));
  return run;
}

TEST(SessionStrategies, NonLearnerKeepsItsBeliefAndOptimizesItsOwnWeights) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto run = drive_and_check(make_config(Strategy::non_learner, 8), seed, {0.3, 0.7});
    for (const auto& b : run.beliefs) EXPECT_EQ(b, run.beliefs.front());
    for (const auto& r : run.records) EXPECT_FALSE(r.belief_updated);
  }
}

TEST(SessionStrategies, NonAdaptiveLearnerLearnsButOptimizesItsOwnWeights) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    auto config = make_config(Strategy::non_adaptive_learner, 8);
    const auto run = drive_and_check(config, seed, {0.3, 0.7});
    EXPECT_NE(run.beliefs.back(), run.beliefs.front());
    for (const auto& p : run.prompts) expect_weights_near(p.optimized_weights, config.prior->mean(), 1e-15, "w^r");
  }
}

TEST(SessionStrategies, AdaptiveLearnerOptimizesThePosteriorMean) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto run = drive_and_check(make_config(Strategy::adaptive_learner, 8), seed, {0.3, 0.7});
    EXPECT_NE(run.beliefs.back(), run.beliefs.front());
    // From the second site on, the optimized weights are the previous site's posterior mean.
    for (std::size_t i = 1; i < run.prompts.size(); ++i)
      expect_weights_near(run.prompts[i].optimized_weights, run.records[i - 1].weight_estimate, 1e-15, "ŵ");
  }
}

TEST(SessionStrategies, AlignedIsANonLearnerWithTheHumansWeights) {
  auto config = make_config(Strategy::aligned, 6);
  config.robot_weights = Weights{0.3, 0.7};
  const auto run = drive_and_check(config, 4, {0.3, 0.7});
  for (const auto& p : run.prompts) expect_weights_near(p.optimized_weights, {0.3, 0.7}, 1e-15, "aligned");
  for (const auto& b : run.beliefs) EXPECT_EQ(b, run.beliefs.front());
}

TEST(SessionStrategies, OtherBehaviourModelsAndTrustSources) {
  for (BM model : {BM::reverse_psychology, BM::disuse}) {
    for (Strategy s : {Strategy::non_learner, Strategy::non_adaptive_learner, Strategy::adaptive_learner}) {
      auto config = make_config(s, 6);
      config.model.behaviour = model;
      (void)drive_and_check(config, 11, {0.9, 0.1});
    }
  }
  auto config = make_config(Strategy::adaptive_learner, 6);
  config.model.irl_trust = IrlTrust::estimate;
  (void)drive_and_check(config, 12, {0.2, 0.8});
  config = make_config(Strategy::non_adaptive_learner, 6);
  config.robot_weights = Weights{0.65, 0.35};  // explicit w^r instead of the prior mean
  (void)drive_and_check(config, 13, {0.2, 0.8});
}

TEST(SessionStrategies, StrategiesDifferOnlyWhereTheTableSaysSo) {
  // Same scripted responses for all strategies: at the first site every strategy uses the prior mean
  // (= w^r) for everything, so the first prompts coincide.
  std::vector<Prompt> firsts;
  for (Strategy s : {Strategy::non_learner, Strategy::non_adaptive_learner, Strategy::adaptive_learner}) {
    Session session(make_config(s, 4), 0.6);
    firsts.push_back(session.prompt(0.3));
  }
  for (const auto& p : firsts) {
    EXPECT_EQ(p.recommendation, firsts[0].recommendation);
    EXPECT_EQ(p.q, firsts[0].q);
  }
}

TEST(SessionStrategies, LastReportIsTheIrlTrust) {
  // A hand-checkable case: uniform prior on the 0.25 grid, disuse model. Initial report 0.4; at site 0
  // the robot recommends r, the human does the opposite. With trust 0.4 the update is the one of
  // irl_test's OneObservationDisuseByHand when r = 0 (all mass on w_h ∈ {¾, 1}).
  SessionConfig c;
  c.scenario = std::make_shared<const Scenario>(search_and_threat());
  c.strategy = Strategy::non_adaptive_learner;
  c.model.grid_step = 0.25;
  c.model.behaviour = BM::disuse;
  c.prior = std::make_shared<const WeightBelief>(WeightBelief::uniform(std::make_shared<const WeightGrid>(2, 0.25)));
  c.prior_threats = {0.575, 0.575};
  Session s(c, 0.4);
  const Prompt& p = s.prompt(0.5);
  const SiteRecord r = s.submit({1 - p.recommendation, 0, 0.8});
  WeightBelief manual = *c.prior;
  manual.update(*c.scenario, BM::disuse, 0.2, p.recommendation, 1 - p.recommendation, 0.4, 0.5);
  EXPECT_EQ(probs(s.belief()), probs(manual));
  if (p.recommendation == 0) {
    EXPECT_NEAR(r.weight_estimate[0], 0.875, 1e-12);
  }
}

// model.md §6: Experiment 2 starts from the uniform prior and the robot's own weight is its mean, 0.5,
// exactly: the tie of model.md at a threat (w_h·H = w_t·C = 5) must not be broken by round-off (π_0 at
// d = 0.575 is 1 − d = 0.425, a recommendation to use the robot at a threat is a tie success, and the
// non-learner's first-site Q values are −30.998 / −33.349).
TEST(SessionStrategies, UniformPriorMeanIsExactlyOneHalf) {
  SessionConfig c = make_config(Strategy::non_learner, 40);
  c.prior = std::make_shared<const WeightBelief>(WeightBelief::uniform(std::make_shared<const WeightGrid>(2, 0.05)));
  Session s(c, 0.6);
  const Scenario& sc = *c.scenario;
  EXPECT_EQ(s.robot_weights()[0], 0.5) << std::setprecision(17) << "w^r_health = " << s.robot_weights()[0];
  EXPECT_EQ(s.robot_weights()[1], 0.5) << std::setprecision(17) << "w^r_time = " << s.robot_weights()[1];
  double pi[2];
  success_probabilities(sc, s.robot_weights(), 0.575, pi);
  EXPECT_NEAR(pi[0], 0.425, 1e-12);  // D = 1 is a tie, not a strict success
  EXPECT_NEAR(pi[1], 0.0, 1e-12);
  EXPECT_TRUE(recommendation_succeeded(sc, s.robot_weights(), 1, 1));  // tie counts as success
  EXPECT_TRUE(recommendation_succeeded(sc, s.robot_weights(), 1, 0));
  const Prompt& p = s.prompt(0.3);
  std::vector<double> threats(40, 0.575);
  threats[0] = 0.3;
  const Weights half{0.5, 0.5};
  MdpSolver solver(sc);
  const MdpSolution exact =
      solver.solve({threats, s.trust_fit().theta, 0, 0, half, half, BM::bounded_rationality_disuse, 0.2, 0.9});
  EXPECT_NEAR(p.q[0], exact.q[0], 1e-9);
  EXPECT_NEAR(p.q[1], exact.q[1], 1e-9);
}

TEST(Summary, HandExample) {
  const Scenario sc = search_and_threat();
  std::vector<SiteRecord> records(3);
  records[0].trust_report = 0.5, records[0].agreed = true, records[0].world_spent = {0, 20};
  records[1].trust_report = 0.7, records[1].agreed = false, records[1].world_spent = {5, 55};
  records[2].trust_report = 0.9, records[2].agreed = true, records[2].world_spent = {10, 300};
  // average (0.5 + 0.7 + 0.9)/3 = 0.7, end 0.9, 2 agreements;
  // performance = 0.6·(100 − 100·10/100) + 0.4·(100 − 100·300/1500) = 0.6·90 + 0.4·80 = 86
  const MissionSummary m = summarize(sc, records, Weights{0.6, 0.4});
  EXPECT_NEAR(m.average_trust, 0.7, 1e-12);
  EXPECT_EQ(m.end_trust, 0.9);
  EXPECT_EQ(m.agreements, 2);
  EXPECT_EQ(m.world_spent, (std::vector<double>{10, 300}));
  EXPECT_NEAR(m.performance, 86.0, 1e-12);
  // A pure-health preference: 90; pure time: 80
  EXPECT_NEAR(summarize(sc, records, Weights{1, 0}).performance, 90.0, 1e-12);
  EXPECT_NEAR(summarize(sc, records, Weights{0, 1}).performance, 80.0, 1e-12);
  EXPECT_INVALID_INPUT(summarize(sc, {}, Weights{0.6, 0.4}), "no sites");
  EXPECT_INVALID_INPUT(summarize(sc, records, Weights{0.6, 0.6}), "preference");
  EXPECT_INVALID_INPUT(summarize(sc, records, Weights{1.0}), "preference");
}

TEST(Summary, OfASimulatedMission) {
  // summarize() over a real run: the measures of model.md §7 recomputed from the records.
  auto config = make_config(Strategy::adaptive_learner, 10);
  LayoutOptions lo;
  lo.sites = 10;
  const MissionLayout layout = generate_layout(8, lo);
  sim::Participant human;
  human.theta = {60, 30, 15, 35};
  human.weights = {0.8, 0.2};
  Rng rng(8);
  const sim::MissionRun run = sim::run_mission(human, config, layout, rng);
  ASSERT_EQ(run.records.size(), 10u);
  const Weights& pref = run.preference;
  ASSERT_EQ(pref.size(), 2u);
  EXPECT_NEAR(pref[0] + pref[1], 1.0, 1e-12);
  const MissionSummary m = summarize(*config.scenario, run.records, pref);
  double sum = 0, lost = 0, time = 0;
  int agree = 0;
  for (const auto& r : run.records) {
    sum += r.trust_report;
    agree += r.action == r.recommendation;
    lost += 5.0 * (r.threat == 1 && r.action == 0);
    time += r.action == 1 ? 35.0 : 20.0;
  }
  EXPECT_NEAR(m.average_trust, sum / 10, 1e-12);
  EXPECT_EQ(m.end_trust, run.records.back().trust_report);
  EXPECT_EQ(m.agreements, agree);
  EXPECT_NEAR(m.world_spent[0], lost, 1e-9);
  EXPECT_NEAR(m.world_spent[1], time, 1e-9);
  const double health_pct = 100.0 * (100.0 - lost) / 100.0, time_pct = 100.0 * time / 1500.0;
  EXPECT_NEAR(m.performance, pref[0] * health_pct + pref[1] * (100.0 - time_pct), 1e-9);
  EXPECT_NEAR(run.preference[0], 0.8, 1e-12);  // no slider noise by default
}

TEST(Summary, HealthIsFlooredAtZeroTimeIsNot) {
  // model.md §7: 23 threats met alone at 5 points each would be −15 of 100; health stops at 0, the time
  // used is not capped, and the model's own costs are untouched (the records' Q-values are the same).
  SearchThreatCosts costs;
  costs.time_budget_s = 600;  // 40 sites alone take 800 s: over the budget
  auto floored = std::make_shared<const Scenario>(search_and_threat(costs));
  EXPECT_TRUE(floored->objectives()[0].floored);
  EXPECT_FALSE(floored->objectives()[1].floored);
  auto config = make_config(Strategy::non_learner, 40, floored);
  Session s(config, 0.5);
  std::vector<SiteRecord> records;
  for (int i = 0; i < 40; ++i) {
    s.prompt(0.9);
    records.push_back(s.submit({0, i < 23 ? 1 : 0, 0.5}));
    const double expected_lost = std::min(5.0 * std::min(i + 1, 23), 100.0);
    ASSERT_EQ(records.back().world_spent[0], expected_lost) << "site " << i + 1;
    ASSERT_EQ(records.back().world_spent[1], 20.0 * (i + 1)) << "site " << i + 1;
  }
  EXPECT_EQ(records[19].world_spent[0], 100.0);  // the 20th threat takes the last 5 points
  const MissionSummary m = summarize(*floored, records, Weights{0.5, 0.5});
  EXPECT_EQ(m.world_spent, (std::vector<double>{100.0, 800.0}));
  // 0.5·0 (health, not −15) + 0.5·(100 − 100·800/600)
  EXPECT_NEAR(m.performance, 0.5 * 0.0 + 0.5 * (100.0 - 100.0 * 800.0 / 600.0), 1e-12);
  // An objective that is not floored is summed as it is.
  Scenario plain = search_and_threat(costs);
  std::vector<Objective> objectives = plain.objectives();
  objectives[0].floored = false;
  auto unfloored = std::make_shared<const Scenario>(Scenario("s", plain.actions(), objectives));
  Session u(make_config(Strategy::non_learner, 40, unfloored), 0.5);
  SiteRecord last;
  for (int i = 0; i < 40; ++i) {
    u.prompt(0.9);
    last = u.submit({0, i < 23 ? 1 : 0, 0.5});
  }
  EXPECT_EQ(last.world_spent[0], 115.0);
}

TEST(SessionThreeByThree, EndToEnd) {
  auto scenario = std::make_shared<const Scenario>(test::three_by_three());
  for (Strategy s : {Strategy::non_learner, Strategy::non_adaptive_learner, Strategy::adaptive_learner}) {
    auto config = make_config(s, 8, scenario, 0.25);
    const auto run = drive_and_check(config, 21, {0.2, 0.5, 0.3});
    ASSERT_EQ(run.records.size(), 8u);
    for (const auto& r : run.records) {
      EXPECT_GE(r.recommendation, 0);
      EXPECT_LT(r.recommendation, 3);
      EXPECT_EQ(r.weight_estimate.size(), 3u);
      EXPECT_NEAR(r.weight_estimate[0] + r.weight_estimate[1] + r.weight_estimate[2], 1.0, 1e-12);
      EXPECT_EQ(r.world_spent.size(), 3u);
    }
  }
  // And through the simulated participant and summarize().
  auto config = make_config(Strategy::adaptive_learner, 12, scenario, 0.1);
  LayoutOptions lo;
  lo.sites = 12;
  sim::Participant human;
  human.theta = {20, 10, 5, 10};
  human.weights = {0.1, 0.6, 0.3};
  Rng rng(3);
  const auto run = sim::run_mission(human, config, generate_layout(5, lo), rng);
  ASSERT_EQ(run.records.size(), 12u);
  const MissionSummary m = summarize(*scenario, run.records, Weights{0.1, 0.6, 0.3});
  EXPECT_TRUE(std::isfinite(m.performance));
  EXPECT_EQ(m.world_spent.size(), 3u);
  // Performance = Σ_k pref_k·(100 − 100·spent_k / budget_k)
  double expected = 0;
  for (int k = 0; k < 3; ++k)
    expected += Weights{0.1, 0.6, 0.3}[k] * (100 - 100 * m.world_spent[k] / scenario->objectives()[k].budget);
  EXPECT_NEAR(m.performance, expected, 1e-9);
}

TEST(Strategy, NamesAndTraits) {
  for (Strategy s :
       {Strategy::non_learner, Strategy::non_adaptive_learner, Strategy::adaptive_learner, Strategy::aligned})
    EXPECT_EQ(strategy_from_string(to_string(s)), s);
  EXPECT_FALSE(strategy_from_string("adaptive").has_value());
  // model.md §6 table
  EXPECT_FALSE(traits(Strategy::non_learner).updates_belief);
  EXPECT_FALSE(traits(Strategy::non_learner).models_with_estimate);
  EXPECT_FALSE(traits(Strategy::non_learner).optimizes_estimate);
  EXPECT_TRUE(traits(Strategy::non_adaptive_learner).updates_belief);
  EXPECT_TRUE(traits(Strategy::non_adaptive_learner).models_with_estimate);
  EXPECT_FALSE(traits(Strategy::non_adaptive_learner).optimizes_estimate);
  EXPECT_TRUE(traits(Strategy::adaptive_learner).updates_belief);
  EXPECT_TRUE(traits(Strategy::adaptive_learner).models_with_estimate);
  EXPECT_TRUE(traits(Strategy::adaptive_learner).optimizes_estimate);
}

}  // namespace
}  // namespace tava

// Benchmarks of the core model (targets in bench/README.md). Run: build/bench/tava_bench
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "tava/core/layout.hpp"
#include "tava/core/mdp.hpp"
#include "tava/core/session.hpp"
#include "tava/sim/participant.hpp"

namespace {

using namespace tava;

// The paper's task generalised (model.md §8): objectives health / time / battery, actions alone / drone /
// armored; costs [outcome][action] in model units, world costs in points, s and %.
Scenario three_objectives() {
  Objective health{"health", "points", 100.0, {{0, 0, 0}, {10, 4, 0}}, {{0, 0, 0}, {5, 2, 0}}, /*floored*/ true};
  Objective time{"time", "s", 1500.0, {{0, 4, 10}, {0, 4, 10}}, {{20, 26, 35}, {20, 26, 35}}};
  Objective battery{"battery", "%", 100.0, {{0, 5, 2}, {0, 5, 2}}, {{0, 10, 4}, {0, 10, 4}}};
  return Scenario("alone-drone-armored", {"alone", "drone", "armored"}, {health, time, battery});
}

// One K-site solve of the trust-aware MDP (model.md §5).
void solve_benchmark(benchmark::State& state, int k, const Scenario& scenario, const Weights& robot,
                     const Weights& model) {
  std::vector<double> threats(k, 0.575);
  threats[0] = 0.7;
  MdpSolver solver(scenario);
  MdpProblem problem{threats, {60, 30, 15, 35}, 3, 2, robot, model};
  for (auto _ : state) {
    benchmark::DoNotOptimize(solver.solve(problem));
  }
}

void BM_Solve(benchmark::State& state) {
  solve_benchmark(state, static_cast<int>(state.range(0)), search_and_threat(), {0.8, 0.2}, {0.7, 0.3});
}
BENCHMARK(BM_Solve)->Arg(40)->Arg(100)->Unit(benchmark::kMicrosecond);

void BM_Solve_m3n3_K40(benchmark::State& state) {
  solve_benchmark(state, 40, three_objectives(), {0.6, 0.25, 0.15}, {0.5, 0.3, 0.2});
}
BENCHMARK(BM_Solve_m3n3_K40)->Unit(benchmark::kMicrosecond);

SessionConfig make_config(Strategy strategy, const std::string& prior_name,
                          const Scenario& scenario = search_and_threat(), double step = 0.05) {
  auto grid = std::make_shared<const WeightGrid>(scenario.num_objectives(), step);
  SessionConfig config;
  config.scenario = std::make_shared<const Scenario>(scenario);
  config.strategy = strategy;
  config.model.grid_step = step;
  config.prior = std::make_shared<const WeightBelief>(prior_name == "uniform"
                                                          ? WeightBelief::uniform(grid)
                                                          : WeightBelief::dirichlet(grid, kInformedPriorConcentration));
  return config;
}

sim::Participant make_participant(Weights weights = {0.8, 0.2}) {
  sim::Participant human;
  human.theta = {60.0, 30.0, 15.0, 35.0};
  human.weights = std::move(weights);
  return human;
}

// A whole 40-site mission of one strategy: Session construction, 40 × (solve + IRL update + trust refit),
// with a simulated participant answering.
void BM_Mission(benchmark::State& state) {
  const auto strategy = static_cast<Strategy>(state.range(0));
  const SessionConfig config = make_config(strategy, "uniform");
  const sim::Participant human = make_participant();
  std::uint64_t seed = 0;
  for (auto _ : state) {
    const MissionLayout layout = generate_layout(++seed % 64);
    Rng rng = Rng::derive(seed, {1});
    benchmark::DoNotOptimize(sim::run_mission(human, config, layout, rng));
  }
  state.SetLabel(std::string(to_string(strategy)));
}
BENCHMARK(BM_Mission)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// One full per-site decision of the adaptive learner: submit (IRL update + p_j + trust refit) and the
// next prompt (MDP solve). Each site is timed on its own; the median over all sites is reported.
void site_decision_benchmark(benchmark::State& state, const SessionConfig& base, const sim::Participant& human) {
  std::vector<double> site_us;
  std::uint64_t seed = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const MissionLayout layout = generate_layout(++seed % 64);
    SessionConfig config = base;
    config.prior_threats = layout.prior_threat;
    Rng rng = Rng::derive(seed, {1});
    Session session(config, 0.7);
    session.prompt(layout.after_scan[0]);
    state.ResumeTiming();
    for (int i = 0; i < layout.sites(); ++i) {
      const int action = sim::choose_action(
          *config.scenario, human, session.prompt(layout.after_scan[i]).recommendation, 0.7, layout.after_scan[i], rng);
      const double report = sim::slider_report(human, rng.beta(60, 30));
      const auto start = std::chrono::steady_clock::now();
      session.submit({action, layout.threat[i], report});
      if (!session.finished()) benchmark::DoNotOptimize(session.prompt(layout.after_scan[i + 1]));
      site_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count());
    }
  }
  std::sort(site_us.begin(), site_us.end());
  state.counters["site_median_us"] = site_us[site_us.size() / 2];
  state.counters["site_p95_us"] = site_us[site_us.size() * 95 / 100];
  state.counters["site_max_us"] = site_us.back();
  state.counters["grid_points"] = static_cast<double>(base.prior->grid().size());
}

void BM_SiteDecision(benchmark::State& state) {
  site_decision_benchmark(state, make_config(Strategy::adaptive_learner, "uniform"), make_participant());
}
BENCHMARK(BM_SiteDecision)->Unit(benchmark::kMillisecond);

// The same with m = 3 objectives, n = 3 actions and the IRL grid at step 0.05 over the 3-simplex (231 points).
void BM_SiteDecision_m3n3_grid005(benchmark::State& state) {
  site_decision_benchmark(state, make_config(Strategy::adaptive_learner, "uniform", three_objectives(), 0.05),
                          make_participant({0.5, 0.3, 0.2}));
}
BENCHMARK(BM_SiteDecision_m3n3_grid005)->Unit(benchmark::kMillisecond);

// One trust refit with 21 reports, warm-started from the previous estimate (as in a Session).
void BM_TrustRefit(benchmark::State& state) {
  TrustEstimator estimator;
  Rng rng(7);
  const TrustParams truth{60, 30, 15, 35};
  estimator.add_report(0, 0, rng.beta(60, 30));
  int s = 0, f = 0;
  for (int i = 0; i < 20; ++i) {
    (rng.bernoulli(0.8) ? s : f) += 1;
    const BetaShape shape = trust_distribution(truth, s, f);
    estimator.add_report(s, f, rng.beta(shape.alpha, shape.beta));
  }
  const TrustFit previous = estimator.fit(estimator.initial_guess(0.66));
  TrustParams warm = previous.theta;
  warm.v_s *= 1.05;
  warm.alpha0 *= 0.97;
  for (auto _ : state) benchmark::DoNotOptimize(estimator.fit(warm));
}
BENCHMARK(BM_TrustRefit)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

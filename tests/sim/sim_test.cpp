// Tests of libs/sim: the population sampler, the study design, reproducibility, prior learning, power.
#include <gtest/gtest.h>

#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <map>
#include <set>

#include "tava/core/error.hpp"
#include "tava/sim/power.hpp"
#include "tava/sim/study_runner.hpp"
#include "tava/study/prior_learning.hpp"
#include "tava/study/study.hpp"

namespace {

using namespace tava;

study::Study small_study(const std::string& preset = "exp2", int sites = 10) {
  study::Study s = study::preset(preset);
  s.sites = sites;
  s.layout.sites = sites;
  return s;
}

std::vector<sim::ParticipantResult> run_all(const sim::StudyRunner& runner, int participants, int threads,
                                            std::uint64_t seed = 7) {
  std::vector<sim::ParticipantResult> out;
  sim::RunOptions options;
  options.seed = seed;
  options.first = 0;
  options.last = participants;
  options.threads = threads;
  runner.run(options, [&](sim::ParticipantResult&& r) { out.push_back(std::move(r)); });
  return out;
}

TEST(Population, SamplesMembersOfTheEmbeddedBhatPopulationClampedIntoTheBounds) {
  const study::Study s = small_study();
  const sim::PopulationSampler sampler(s);
  const auto& population = sampler.trust_population();
  EXPECT_EQ(population.members.size(), 45u);  // 31 + 9 + 5, none rejected under "clamp"
  EXPECT_EQ(population.rejected, 0);
  EXPECT_EQ(population.clamped, 2);  // β0 ≈ 0.003 (disbeliever) and α0 ≈ 0.44 (oscillator) are below 1
  const auto lo = s.model.trust.bounds.lower(), hi = s.model.trust.bounds.upper();
  for (const auto& m : population.members) {
    const double x[4] = {m.alpha0, m.beta0, m.v_s, m.v_f};
    for (int k = 0; k < 4; ++k) {
      EXPECT_GE(x[k], lo[k]);
      EXPECT_LE(x[k], hi[k]);
    }
  }
  Rng rng(11);
  double sum = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const sim::Participant p = sampler.sample(rng);
    EXPECT_NEAR(p.weights[0] + p.weights[1], 1.0, 1e-12);
    EXPECT_EQ(p.kappa, 1.0);
    sum += p.weights[0];
  }
  // Beta(mean 0.8, concentration 10): SD = sqrt(0.8·0.2/11) ≈ 0.121, so the SE of the mean is ≈ 0.0019.
  EXPECT_NEAR(sum / n, 0.8, 0.01) << "seed 11";
}

TEST(Population, RejectRuleDropsMembersOutsideTheBounds) {
  study::Study s = small_study();
  s.population.out_of_bounds = "reject";
  const sim::PopulationSampler sampler(s);
  EXPECT_EQ(sampler.trust_population().members.size(), 43u);
  EXPECT_EQ(sampler.trust_population().rejected, 2);
}

TEST(Design, LatinSquareIsBalancedAndEveryParticipantMeetsEveryStrategyOnce) {
  const sim::StudyRunner runner(small_study());
  const auto results = run_all(runner, 12, 2);
  std::map<std::pair<int, std::string>, int> position_counts;  // (mission position, strategy) → participants
  for (const auto& p : results) {
    ASSERT_EQ(p.missions.size(), 3u);
    std::set<std::string> seen;
    for (const auto& m : p.missions) {
      seen.insert(m.strategy);
      ++position_counts[{m.mission, m.strategy}];
    }
    EXPECT_EQ(seen.size(), 3u) << "participant " << p.index;
  }
  ASSERT_EQ(position_counts.size(), 9u);
  for (const auto& [key, count] : position_counts) EXPECT_EQ(count, 4) << "position " << key.first << " " << key.second;
}

TEST(Design, LayoutsAreFixedPerMissionPosition) {
  const sim::StudyRunner runner(small_study());
  const auto results = run_all(runner, 6, 1);
  for (const auto& p : results)
    for (const auto& m : p.missions) EXPECT_EQ(m.layout_seed, runner.study().layout_seeds[m.mission - 1]);
}

TEST(Design, CommonRandomNumbersGiveTheSameInitialTrustAndPreferenceInEveryMission) {
  const sim::StudyRunner runner(small_study());
  for (const auto& p : run_all(runner, 5, 1)) {
    for (const auto& m : p.missions) {
      EXPECT_EQ(m.initial_trust, p.missions[0].initial_trust);
      EXPECT_EQ(m.preference, p.missions[0].preference);
      EXPECT_EQ(m.true_weights, p.missions[0].true_weights);
    }
  }
}

TEST(Reproducibility, SameSeedGivesIdenticalRowsWhateverTheThreadCount) {
  const sim::StudyRunner runner(small_study());
  const auto one = run_all(runner, 40, 1);
  const auto two = run_all(runner, 40, 2);
  const auto four = run_all(runner, 40, 4);
  ASSERT_EQ(one.size(), 40u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].trials_csv, two[i].trials_csv);
    EXPECT_EQ(one[i].missions_csv, four[i].missions_csv);
  }
  const auto other_seed = run_all(runner, 40, 2, 8);
  EXPECT_NE(one[0].trials_csv + one[1].trials_csv, other_seed[0].trials_csv + other_seed[1].trials_csv);
}

TEST(Reproducibility, AParticipantDependsOnlyOnSeedAndIndexNotOnTheSlice) {
  const sim::StudyRunner runner(small_study());
  const auto whole = run_all(runner, 10, 2);
  sim::RunOptions slice;
  slice.seed = 7;
  slice.first = 6;
  slice.last = 10;
  std::vector<sim::ParticipantResult> part;
  runner.run(slice, [&](sim::ParticipantResult&& r) { part.push_back(std::move(r)); });
  ASSERT_EQ(part.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(part[i].trials_csv, whole[6 + i].trials_csv);
}

// The truth never reaches a strategy: a Session fed only the observable inputs (scans, choices, outcomes,
// trust reports) of a simulated mission reproduces every record of that mission.
TEST(TruthApart, ReplayingTheObservablesReproducesTheMission) {
  const study::Study st = small_study("exp1", 20);
  auto scenario = std::make_shared<const Scenario>(st.scenario());
  auto grid = std::make_shared<const WeightGrid>(2, st.model.grid_step);
  SessionConfig config;
  config.scenario = scenario;
  config.model = st.model;
  config.strategy = Strategy::adaptive_learner;
  config.prior = std::make_shared<const WeightBelief>(WeightBelief::dirichlet(grid, kInformedPriorConcentration));
  sim::Participant person;
  person.theta = {40, 20, 10, 30};
  person.weights = {0.3, 0.7};
  const MissionLayout layout = generate_layout(5, st.layout);
  Rng rng(3);
  const sim::MissionRun run = sim::run_mission(person, config, layout, rng);

  config.prior_threats = layout.prior_threat;
  Session replay(config, run.initial_trust);
  for (const auto& rec : run.records) {
    const Prompt& prompt = replay.prompt(rec.after_scan);
    EXPECT_EQ(prompt.recommendation, rec.recommendation);
    const SiteRecord again = replay.submit({rec.action, rec.threat, rec.trust_report});
    EXPECT_EQ(again.success, rec.success);
    EXPECT_EQ(again.trust_estimate, rec.trust_estimate);
    EXPECT_EQ(again.weight_estimate, rec.weight_estimate);
  }
}

TEST(TruthApart, OnlyTheAlignedBaselineIsGivenTheTrueWeights) {
  study::Study st = small_study();
  st.strategies = {Strategy::non_learner, Strategy::aligned};
  st.latin_square = {{0, 1}, {1, 0}};
  st.layout_seeds = {1, 2};
  const sim::StudyRunner runner(st);
  for (const auto& p : run_all(runner, 4, 1)) {
    for (const auto& m : p.missions) {
      if (m.strategy == "aligned") {
        EXPECT_EQ(m.prior, "true-weights");
        EXPECT_NEAR(m.estimated_weights[0], 0.5, 1e-12);  // it does not learn: the belief stays the prior
      } else {
        EXPECT_EQ(m.prior, "uniform");
      }
    }
  }
}

TEST(PriorLearning, RecoversTheMeanOfThePopulationItWasSimulatedFrom) {
  study::Study st = small_study("exp2", 40);
  // With informative choices (κ = 1 in the model and in the people) each posterior is close to the truth;
  // with weak ones the uniform prior pulls every posterior, and so their average, towards 0.5.
  st.model.kappa = 1.0;
  st.population.health_weight = study::Distribution::beta(0.3, 20.0);
  st.population.kappa = study::Distribution::constant(st.model.kappa);  // the robot's model is then correct
  const sim::StudyRunner runner(st);
  // Observations per participant as `tava prior learn` builds them from trials.csv.
  std::vector<std::vector<study::ChoiceObservation>> participants;
  auto scenario = std::make_shared<const Scenario>(st.scenario());
  for (int i = 0; i < 150; ++i) {
    Rng person_rng = Rng::derive(9, {static_cast<std::uint64_t>(i), 1});
    const sim::Participant person = runner.sampler().sample(person_rng);
    std::vector<study::ChoiceObservation> observations;
    for (int mission = 0; mission < 3; ++mission) {
      SessionConfig config;
      config.scenario = scenario;
      config.model = st.model;
      config.strategy = Strategy::non_learner;
      config.prior = std::make_shared<const WeightBelief>(
          WeightBelief::uniform(std::make_shared<const WeightGrid>(2, st.model.grid_step)));
      Rng rng = Rng::derive(9, {static_cast<std::uint64_t>(i), 2, static_cast<std::uint64_t>(mission)});
      const auto run = sim::run_mission(person, config, generate_layout(100 + mission, st.layout), rng);
      double trust = run.initial_trust;
      for (const auto& r : run.records) {
        observations.push_back({r.recommendation, r.action, trust, r.after_scan});
        trust = r.trust_report;
      }
    }
    participants.push_back(std::move(observations));
  }
  const WeightBelief learned =
      study::learn_prior(participants, *scenario, st.model, std::make_shared<const WeightGrid>(2, st.model.grid_step));
  EXPECT_NEAR(learned.mean()[0], 0.3, 0.05) << "seed 9";
  // The learned prior is concentrated where the population is: more mass below 0.5 than above.
  double below = 0.0;
  for (std::size_t i = 0; i < learned.grid().size(); ++i)
    if (learned.grid().point(i)[0] < 0.5) below += learned.probabilities()[i];
  EXPECT_GT(below, 0.75);
  double total = 0.0;
  for (double p : learned.probabilities()) total += p;
  EXPECT_NEAR(total, 1.0, 1e-12);
}

// A measure of a mission row, read from the row itself (not through study::measure).
double measure_of(const study::MissionRow& row, const std::string& measure) {
  if (measure == "average_trust") return row.average_trust;
  if (measure == "end_trust") return row.end_trust;
  if (measure == "agreements") return row.agreements;
  if (measure == "performance") return row.performance;
  ADD_FAILURE() << "unknown measure " << measure;
  return 0.0;
}

// Power by hand: replication r of n participants is the study run with the seed derive(seed, {n, r}) (power.hpp);
// its p is the one-way repeated-measures ANOVA's (sums of squares below, p from the F distribution; GG-corrected
// cells are only checked against the uncorrected F) and its pairwise p-values are Bonferroni-adjusted paired t
// tests (p = min(1, 3·2·(1 − T_{n−1}(|t|)))). Deterministic: the same with 1 and 2 threads.
TEST(Power, EachReplicationIsTheRmAnovaOfItsOwnSimulatedStudy) {
  const sim::StudyRunner runner(small_study("exp2", 10));
  constexpr int kN = 6, kReplications = 6;
  sim::PowerOptions options;
  options.participants = {kN};
  options.replications = kReplications;
  options.seed = 5;
  options.threads = 2;
  const auto a = sim::run_power(runner, options);
  options.threads = 1;
  const auto b = sim::run_power(runner, options);
  const auto& measures = sim::power_measures();
  ASSERT_EQ(a.size(), kReplications * measures.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].F, b[i].F);
    EXPECT_EQ(a[i].p, b[i].p);
    EXPECT_EQ(a[i].pairwise_p, b[i].pairwise_p);
  }

  const std::vector<std::string> strategies{"non-learner", "non-adaptive-learner", "adaptive-learner"};
  constexpr std::size_t k = 3;
  std::map<std::string, int> significant;
  int uncorrected = 0, pairs_checked = 0;
  for (int r = 0; r < kReplications; ++r) {
    sim::RunOptions run;
    run.seed = Rng::derive(options.seed, {static_cast<std::uint64_t>(kN), static_cast<std::uint64_t>(r)}).next();
    run.first = 0;
    run.last = kN;
    run.format_csv = false;
    std::vector<sim::ParticipantResult> people;
    runner.run(run, [&](sim::ParticipantResult&& p) { people.push_back(std::move(p)); });
    ASSERT_EQ(people.size(), static_cast<std::size_t>(kN));
    for (std::size_t m = 0; m < measures.size(); ++m) {
      const sim::ReplicationResult& got = a[static_cast<std::size_t>(r) * measures.size() + m];
      ASSERT_EQ(got.replication, r);
      ASSERT_EQ(got.measure, measures[m]);
      double x[kN][k];
      for (int i = 0; i < kN; ++i) {
        ASSERT_EQ(people[i].missions.size(), k);
        for (const auto& mission : people[i].missions) {
          const auto j = std::find(strategies.begin(), strategies.end(), mission.strategy) - strategies.begin();
          ASSERT_LT(j, 3);
          x[i][j] = measure_of(mission, measures[m]);
        }
      }
      double grand = 0.0, row[kN] = {}, col[k] = {};
      for (int i = 0; i < kN; ++i)
        for (std::size_t j = 0; j < k; ++j) grand += x[i][j], row[i] += x[i][j] / k, col[j] += x[i][j] / kN;
      grand /= kN * k;
      double ss_total = 0.0, ss_effect = 0.0, ss_subjects = 0.0;
      for (int i = 0; i < kN; ++i)
        for (std::size_t j = 0; j < k; ++j) ss_total += (x[i][j] - grand) * (x[i][j] - grand);
      for (std::size_t j = 0; j < k; ++j) ss_effect += kN * (col[j] - grand) * (col[j] - grand);
      for (int i = 0; i < kN; ++i) ss_subjects += k * (row[i] - grand) * (row[i] - grand);
      const double ss_error = ss_total - ss_effect - ss_subjects;
      const double df1 = k - 1, df2 = (k - 1) * (kN - 1);
      const std::string where = measures[m] + " replication " + std::to_string(r);
      if (ss_error > 1e-9 * ss_total) {
        const double F = (ss_effect / df1) / (ss_error / df2);
        EXPECT_NEAR(got.F, F, 1e-9 * std::max(1.0, F)) << where;
        if (!got.corrected) {
          ++uncorrected;
          EXPECT_NEAR(got.p, boost::math::cdf(boost::math::complement(boost::math::fisher_f(df1, df2), F)), 1e-9)
              << where;
        }
      }
      significant[measures[m]] += got.p < 0.05;
      ASSERT_EQ(got.pairwise_p.size(), 3u);
      std::size_t pair = 0;
      for (std::size_t u = 0; u < k; ++u) {
        for (std::size_t v = u + 1; v < k; ++v, ++pair) {
          double mean = 0.0, sq = 0.0;
          for (int i = 0; i < kN; ++i) mean += (x[i][u] - x[i][v]) / kN;
          for (int i = 0; i < kN; ++i) sq += (x[i][u] - x[i][v] - mean) * (x[i][u] - x[i][v] - mean);
          const double sd = std::sqrt(sq / (kN - 1));
          if (sd <= 1e-12) continue;
          const double t = mean / (sd / std::sqrt(static_cast<double>(kN)));
          const double p =
              2.0 * boost::math::cdf(boost::math::complement(boost::math::students_t(kN - 1), std::abs(t)));
          EXPECT_NEAR(got.pairwise_p[pair], std::min(1.0, 3.0 * p), 1e-9) << where << " pair " << pair;
          ++pairs_checked;
        }
      }
    }
  }
  EXPECT_GE(uncorrected, 12) << "most cells should be checked against the uncorrected F test";
  EXPECT_GE(pairs_checked, 48);
  for (const auto& cell : sim::summarize_power(a, 0.05)) {
    EXPECT_EQ(cell.replications, kReplications);
    EXPECT_DOUBLE_EQ(cell.power, significant[cell.measure] / static_cast<double>(kReplications)) << cell.measure;
  }
}

TEST(Power, SummaryCountsTheSignificantReplications) {
  std::vector<sim::ReplicationResult> results;
  for (int r = 0; r < 4; ++r) {
    sim::ReplicationResult x;
    x.participants = 10;
    x.replication = r;
    x.measure = "agreements";
    x.p = r == 0 ? 0.2 : 0.01;  // 3 of 4 significant
    x.pairwise_p = {r < 2 ? 0.001 : 0.5};
    results.push_back(x);
  }
  const auto cells = sim::summarize_power(results, 0.05);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_DOUBLE_EQ(cells[0].power, 0.75);
  EXPECT_DOUBLE_EQ(cells[0].pairwise_power[0], 0.5);
}

}  // namespace

namespace {

// Three objectives: the stated preference is 100 whole points (largest remainders), without noise the true weights
// rounded; with noise every allocation still sums to exactly 100 points.
TEST(Preference, MoreThanTwoObjectivesAreOneHundredPointsAllocated) {
  sim::Participant p;
  p.weights = {0.456, 0.321, 0.223};  // 45.6, 32.1, 22.3 points: floors 45 + 32 + 22 = 99, the largest remainder 0.6
  tava::Rng rng(1);
  EXPECT_EQ(sim::stated_preference(p, rng), (tava::Weights{0.46, 0.32, 0.22}));
  p.preference_noise_sd = 0.2;
  for (int i = 0; i < 2000; ++i) {
    const tava::Weights w = sim::stated_preference(p, rng);
    ASSERT_EQ(w.size(), 3u);
    long points = 0;
    for (double x : w) {
      ASSERT_GE(x, 0.0);
      ASSERT_NEAR(x * 100.0, std::round(x * 100.0), 1e-9);  // whole points
      points += std::lround(x * 100.0);
    }
    ASSERT_EQ(points, 100);
  }
  // Two objectives: the paper's slider over the first weight (one draw), the second 1 − it.
  p.weights = {0.8, 0.2};
  p.preference_noise_sd = 0.0;
  EXPECT_EQ(sim::stated_preference(p, rng), (tava::Weights{0.8, 1.0 - 0.8}));
}

}  // namespace

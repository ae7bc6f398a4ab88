// Tests of libs/sim: the population sampler, the study design, reproducibility, prior learning, power.
#include <gtest/gtest.h>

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
      EXPECT_EQ(m.preference_health, p.missions[0].preference_health);
      EXPECT_EQ(m.true_health_weight, p.missions[0].true_health_weight);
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
        EXPECT_NEAR(m.estimated_health_weight, 0.5, 1e-12);  // it does not learn: the belief stays the prior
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
  const WeightBelief learned = study::learn_prior(participants, *scenario, st.model,
                                                  std::make_shared<const WeightGrid>(2, st.model.grid_step));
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

TEST(Power, IsDeterministicAndBetweenZeroAndOne) {
  const sim::StudyRunner runner(small_study("exp2", 10));
  sim::PowerOptions options;
  options.participants = {6};
  options.replications = 6;
  options.threads = 2;
  const auto a = sim::run_power(runner, options);
  options.threads = 1;
  const auto b = sim::run_power(runner, options);
  ASSERT_EQ(a.size(), 6u * sim::power_measures().size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].p, b[i].p);
    EXPECT_EQ(a[i].pairwise_p, b[i].pairwise_p);
    EXPECT_GE(a[i].p, 0.0);
    EXPECT_LE(a[i].p, 1.0);
  }
  for (const auto& cell : sim::summarize_power(a, 0.05)) {
    EXPECT_EQ(cell.replications, 6);
    EXPECT_GE(cell.power, 0.0);
    EXPECT_LE(cell.power, 1.0);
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

TEST(StudyFile, RoundTripsThroughToml) {
  study::Study s = study::preset("exp1");
  s.sites = 12;
  s.model.kappa = 0.35;
  s.population.health_weight = study::Distribution::beta(0.6, 5.0);
  const study::Study back = study::parse_study(study::to_toml(s), "roundtrip.toml");
  EXPECT_EQ(back.sites, 12);
  EXPECT_EQ(back.model.kappa, 0.35);
  EXPECT_EQ(back.prior, "informed");
  EXPECT_EQ(back.population.health_weight.a, 0.6);
  EXPECT_EQ(study::to_toml(back), study::to_toml(s));
}

// The operational keys of [testbed] (the server's cap and the fast-answer threshold) round-trip, are range
// checked, and are left out of the definition the server stores (so a running study may change them).
TEST(StudyFile, OperationalTestbedKeysRoundTripAndStayOutOfTheStoredDefinition) {
  study::Study s = study::preset("exp2");
  EXPECT_EQ(s.testbed.max_participants, 1000);
  EXPECT_EQ(s.testbed.fast_answer_ms, 500);
  const study::Study back = study::parse_study("base = \"exp2\"\n[testbed]\nmax_participants = 40\nfast_answer_ms = 0\n", "ops.toml");
  EXPECT_EQ(back.testbed.max_participants, 40);
  EXPECT_EQ(back.testbed.fast_answer_ms, 0);
  EXPECT_EQ(study::parse_study(study::to_toml(back), "again.toml").testbed.max_participants, 40);
  EXPECT_NE(study::to_toml(back).find("max_participants = 40"), std::string::npos);
  const std::string definition = study::to_toml(back, false);
  EXPECT_EQ(definition.find("max_participants"), std::string::npos);
  EXPECT_EQ(definition.find("fast_answer_ms"), std::string::npos);
  EXPECT_EQ(definition, study::to_toml(s, false)) << "the cap and the threshold do not change the definition";
  for (const char* bad : {"max_participants = 0", "max_participants = 1000001", "fast_answer_ms = -1", "max_participants = \"many\""}) {
    EXPECT_THROW(study::parse_study(std::string("[testbed]\n") + bad + "\n", "bad.toml"), InvalidInput) << bad;
  }
}

TEST(StudyFile, ErrorsNameTheKey) {
  const auto message = [](const std::string& text) {
    try {
      study::parse_study(text, "bad.toml");
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("[model]\nkapa = 0.3\n").find("unknown key 'model.kapa'"), std::string::npos);
  EXPECT_NE(message("[model]\ngamma = 1.5\n").find("model.gamma: 1.5 is outside [0, 1]"), std::string::npos);
  EXPECT_NE(message("sites = \"forty\"\n").find("sites: must be an integer"), std::string::npos);
  EXPECT_NE(message("[robot]\nstrategies = [\"psychic\"]\n").find("'psychic' is not one of"), std::string::npos);
  EXPECT_NE(message("sites = [\n").find("bad.toml:"), std::string::npos);
  EXPECT_NE(message("[layout]\nseeds = [1, 2]\n").find("layout.seeds: has 2 seeds, needs one per mission (3)"),
            std::string::npos);
}

}  // namespace

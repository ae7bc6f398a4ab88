// The own-judgement participant (docs/population.md), the trust-report option, the [population] keys of
// both, and `tava calibrate`'s library (libs/sim calibrate.hpp): target tables, recovery of known
// parameters, determinism, the out-of-sample CI.
#include "tava/sim/calibrate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tava/core/error.hpp"
#include "tava/core/layout.hpp"
#include "tava/sim/participant.hpp"
#include "tava/sim/study_runner.hpp"
#include "tava/study/study.hpp"

namespace {

using namespace tava;
using namespace tava::sim;

Participant person(double health_weight, double kappa) {
  Participant p;
  p.weights = {health_weight, 1.0 - health_weight};
  p.kappa = kappa;
  return p;
}

// w = 0.8, s = 0.3, H = C = 10: E R(alone) = −0.8·0.3·10 = −2.4, E R(robot) = −0.2·10 = −2;
// κ = 1: q_alone = 1 / (1 + e^0.4) = 0.401312.
TEST(OwnJudgement, ChoiceProbabilitiesByHand) {
  const Scenario scenario = search_and_threat({});
  Participant p = person(0.8, 1.0);
  p.model = study::ParticipantModel::own_judgement;
  p.follow_rate = 0.4;
  std::vector<double> probs(2);
  choice_probabilities(scenario, p, 0, 0.5, 0.3, probs);  // follows with 0.4 · 0.5 = 0.2
  const double q0 = 1.0 / (1.0 + std::exp(0.4));
  EXPECT_NEAR(q0, 0.401312, 1e-6);
  EXPECT_NEAR(probs[0], 0.2 + 0.8 * q0, 1e-12);
  EXPECT_NEAR(probs[1], 0.8 * (1.0 - q0), 1e-12);
  choice_probabilities(scenario, p, 1, 0.5, 0.3, probs);
  EXPECT_NEAR(probs[0], 0.8 * q0, 1e-12);
  EXPECT_NEAR(probs[1], 0.2 + 0.8 * (1.0 - q0), 1e-12);
}

TEST(OwnJudgement, RateZeroIgnoresTheRecommendationAndRateOneIsTheDisuseModel) {
  const Scenario scenario = search_and_threat({});
  Participant own = person(0.7, 0.5);
  own.model = study::ParticipantModel::own_judgement;
  own.follow_rate = 0.0;
  std::vector<double> a(2), b(2);
  choice_probabilities(scenario, own, 0, 0.9, 0.6, a);
  choice_probabilities(scenario, own, 1, 0.9, 0.6, b);
  EXPECT_DOUBLE_EQ(a[0], b[0]);
  own.follow_rate = 1.0;
  const Participant disuse = person(0.7, 0.5);  // brd, follows with probability t
  for (int rec : {0, 1}) {
    choice_probabilities(scenario, own, rec, 0.65, 0.6, a);
    choice_probabilities(scenario, disuse, rec, 0.65, 0.6, b);
    EXPECT_DOUBLE_EQ(a[0], b[0]);
    EXPECT_DOUBLE_EQ(a[1], b[1]);
  }
}

// The authors' trust report draws the same reports (one Beta draw per site, the same stream) but chooses with
// the mean trust: with a non-learner the recommendations depend on the reports only, so the reports agree and
// the choices differ somewhere.
TEST(TrustReport, AuthorsReportsTheSameDrawsAndChoosesWithTheMean) {
  study::Study st = study::preset("exp2");
  st.strategies = {Strategy::non_learner};
  st.latin_square = {{0}};
  st.layout_seeds = {101};
  st.population.trust_report = study::TrustReport::authors;
  const StudyRunner authors(st);
  st.population.trust_report = study::TrustReport::model;
  const StudyRunner model(st);
  int differing = 0;
  for (int i = 0; i < 6; ++i) {
    const auto a = authors.run_participant(i, 3, true);
    const auto m = model.run_participant(i, 3, true);
    EXPECT_EQ(a.missions[0].average_trust, m.missions[0].average_trust) << i;
    EXPECT_EQ(a.missions[0].initial_trust, m.missions[0].initial_trust) << i;
    differing += a.trials_csv != m.trials_csv;
  }
  EXPECT_GT(differing, 0);
}

TEST(PopulationKeys, RoundTripAndRules) {
  study::Study st = study::preset("exp2");
  st.population.model = study::ParticipantModel::own_judgement;
  st.population.follow_rate = study::Distribution::beta(0.4, 6.0);
  st.population.trust_report = study::TrustReport::authors;
  const study::Study back = study::parse_study(study::to_toml(st), "x.toml");
  EXPECT_EQ(back.population.model, study::ParticipantModel::own_judgement);
  EXPECT_EQ(back.population.trust_report, study::TrustReport::authors);
  EXPECT_EQ(back.population.follow_rate.kind, study::Distribution::Kind::beta);
  EXPECT_DOUBLE_EQ(back.population.follow_rate.a, 0.4);
  // The stored definition of a default study does not mention the new keys.
  EXPECT_EQ(study::to_toml(study::preset("exp2"), false).find("follow_rate"), std::string::npos);
  try {
    study::parse_study("[population]\nfollow_rate = { distribution = \"constant\", value = 0.5 }\n", "f.toml");
    ADD_FAILURE() << "follow_rate with the disuse model passed";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("population.follow_rate"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("own-judgement"), std::string::npos) << e.what();
  }
  EXPECT_THROW(study::parse_study("[population]\nmodel = \"own-judgement\"\nfollow_rate = { distribution = "
                                  "\"constant\", value = 1.5 }\n",
                                  "f.toml"),
               InvalidInput);
}

// A short study: 10 sites (calibration tests must take seconds).
study::Study small_study() {
  study::Study st = study::preset("exp1");
  st.sites = 10;
  st.layout.sites = 10;
  st.population.model = study::ParticipantModel::own_judgement;
  return st;
}

std::vector<TargetRow> as_targets(const std::vector<Moment>& moments, int n) {
  std::vector<TargetRow> rows;
  for (const auto& m : moments) rows.push_back({m.measure, m.strategy, m.mean, std::max(m.sd, 1e-3), n, true});
  return rows;
}

TEST(Calibrate, RecoversKnownParametersFromATableItSimulated) {
  study::Study truth = small_study();
  set_parameter(truth, "follow_rate", 0.35);
  set_parameter(truth, "scan_a", 9.0);
  const auto targets = as_targets(simulate_moments(truth, 24, 5, 1), 24);

  CalibrateOptions o;
  o.parameters = {{"follow_rate", 0.0, 1.0}, {"scan_a", 1.0, 30.0}};
  o.participants = 24;
  o.seed = 5;  // the target's own participants: the distance is 0 at the truth
  o.max_evaluations = 60;
  o.standard_errors = false;
  const CalibrationResult r = calibrate(small_study(), targets, o);  // starts at follow_rate 1, scan_a 4
  EXPECT_NEAR(r.values[0], 0.35, 0.08);
  EXPECT_NEAR(r.values[1], 9.0, 2.5);
  EXPECT_LT(r.distance, 0.2 * r.start_distance);
  EXPECT_DOUBLE_EQ(r.fitted.population.follow_rate.a, r.values[0]);
}

TEST(Calibrate, SameSeedSameFitAndThreadsDoNotMatter) {
  study::Study truth = small_study();
  set_parameter(truth, "follow_rate", 0.5);
  const auto targets = as_targets(simulate_moments(truth, 12, 9, 1), 30);
  CalibrateOptions o;
  o.parameters = {{"follow_rate", 0.0, 1.0}};
  o.participants = 12;
  o.seed = 2;
  o.max_evaluations = 8;
  o.standard_errors = true;
  const auto one = calibrate(small_study(), targets, o);
  o.threads = 2;
  const auto two = calibrate(small_study(), targets, o);
  EXPECT_EQ(one.values, two.values);
  EXPECT_EQ(one.distance, two.distance);
  EXPECT_EQ(one.evaluations, two.evaluations);
  ASSERT_EQ(one.se.size(), 1u);
  EXPECT_TRUE(std::isnan(one.se[0]) == std::isnan(two.se[0]));
  if (!std::isnan(one.se[0])) {
    EXPECT_EQ(one.se[0], two.se[0]);
  }
  EXPECT_EQ(fit_csv(one.rows), fit_csv(two.rows));
}

TEST(Calibrate, AParameterTheStudyCannotTakeIsAnError) {
  CalibrateOptions o;
  o.parameters = {{"follow_rate", 0.0, 1.0}};
  const std::vector<TargetRow> targets{{"agreements", "non-learner", 30, 4, 30, true}};
  EXPECT_THROW(calibrate(study::preset("exp1"), targets, o), InvalidInput);  // the disuse population has no ρ
  o.parameters = {{"scan_a", 5.0, 2.0}};
  EXPECT_THROW(calibrate(small_study(), targets, o), InvalidInput);
  EXPECT_THROW(default_bounds("charisma"), InvalidInput);
}

std::string error_of(const std::string& csv) {
  try {
    parse_targets(csv, "t.csv");
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.exit_code(), 2);
    return e.what();
  }
  return "no error";
}

TEST(Targets, BadFilesNameTheRowAndTheColumn) {
  const std::string header = "measure,strategy,mean,sd,n\n";
  EXPECT_EQ(error_of("measure,strategy,mean,sd\n"), "t.csv:1: the header must be 'measure,strategy,mean,sd,n'");
  EXPECT_EQ(error_of(header + "agreements,non-learner,36,3.7,30\nagreements,adaptive-learner,x,2.6,30\n"),
            "t.csv:3: mean: 'x' is not a finite number");
  EXPECT_EQ(error_of(header + "agreements,non-learner,36,0,30\n"), "t.csv:2: sd: '0' is not a number > 0");
  EXPECT_EQ(error_of(header + "agreements,non-learner,36,3,2.5\n"),
            "t.csv:2: n: '2.5' is not an integer in [2, 10000000]");
  EXPECT_NE(error_of(header + "charisma,non-learner,36,3,30\n").find("t.csv:2: measure: 'charisma' is not a column"),
            std::string::npos);
  EXPECT_NE(error_of(header + "agreements,robot,36,3,30\n").find("t.csv:2: strategy: 'robot'"), std::string::npos);
  EXPECT_EQ(error_of(header + "agreements,non-learner,36,3\n"),
            "t.csv:2: has 4 fields, needs 5 (measure,strategy,mean,sd,n)");
  EXPECT_NE(error_of(header + "workload,non-learner,36,3,30\n").find("no row of a simulated measure"),
            std::string::npos);
  const auto rows =
      parse_targets(header + "workload,non-learner,36,3,30\nagreements,non-learner,36.03,3.72,30\r\n", "t.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_FALSE(rows[0].simulated);
  EXPECT_TRUE(rows[1].simulated);
  EXPECT_EQ(rows[1].n, 30);
  EXPECT_DOUBLE_EQ(rows[1].sd, 3.72);
}

// mean 10, sd 2, n 25: t_{0.975, 24} = 2.063899, half width 2.063899 · 2/5 = 0.825560.
TEST(Validation, ConfidenceIntervalByHand) {
  const std::vector<TargetRow> targets{{"agreements", "non-learner", 10.0, 2.0, 25, true},
                                       {"workload", "non-learner", 30.0, 2.0, 25, false}};
  const std::vector<Moment> moments{{"agreements", "non-learner", 10.8, 1.0, 100}};
  const auto rows = ci_check(targets, moments);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(rows[0].lo, 10.0 - 0.825560, 1e-5);
  EXPECT_NEAR(rows[0].hi, 10.0 + 0.825560, 1e-5);
  EXPECT_TRUE(rows[0].inside);
  EXPECT_FALSE(ci_check(targets, {{"agreements", "non-learner", 10.83, 1.0, 100}})[0].inside);
  const auto fit = compare(targets, moments);
  ASSERT_EQ(fit.size(), 1u);
  EXPECT_NEAR(fit[0].z_mean, 0.8 / 0.4, 1e-12);
  EXPECT_NEAR(fit[0].z_sd, -1.0 / (2.0 / std::sqrt(48.0)), 1e-12);
  EXPECT_NEAR(distance(fit), fit[0].z_mean * fit[0].z_mean + fit[0].z_sd * fit[0].z_sd, 1e-12);
}

}  // namespace

// The own-judgement participant (docs/population.md), the trust-report option, the [population] keys of
// both, and `tava calibrate`'s library (libs/sim calibrate.hpp): target tables, recovery of known
// parameters, determinism, the out-of-sample CI.
#include "tava/sim/calibrate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "tava/core/error.hpp"
#include "tava/core/layout.hpp"
#include "tava/sim/participant.hpp"
#include "tava/sim/study_runner.hpp"
#include "tava/study/params.hpp"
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

// Conflict discount (docs/population.md §1.1), by hand. Choosing weight 0.8, s = 0.3, H = C = 10: E R(alone) = −2.4,
// E R(robot) = −2. Recommending "alone" the own judgement prefers the robot by Δ = 0.4: with λ = 1,
// g = 2/(1 + e^0.4) = 0.802625, the disuse participant (t = 0.5) follows with f = 0.401312 and otherwise picks by
// brd (q_alone = 1/(1 + e^0.4) = 0.401312): P(alone) = f + (1 − f)·q = 0.641573. Recommending the robot there is no
// conflict (g = 1): P(robot) = 0.5 + 0.5·(1 − q) = 0.799344. The stated weight (0.2 here) plays no part.
TEST(ModelFamily, ConflictDiscountedRelianceByHand) {
  const Scenario scenario = search_and_threat({});
  Participant p = person(0.2, 1.0);
  p.choice_weights = {0.8, 0.2};
  p.discount_slope = 1.0;
  std::vector<double> e{-2.4, -2.0};
  EXPECT_NEAR(conflict_discount(e, 0, 1.0), 0.802625, 1e-6);
  EXPECT_DOUBLE_EQ(conflict_discount(e, 1, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(conflict_discount(e, 0, 0.0), 1.0);
  std::vector<double> probs(2);
  choice_probabilities(scenario, p, 0, 0.5, 0.3, probs);
  EXPECT_NEAR(probs[0], 0.641573, 1e-6);
  EXPECT_NEAR(probs[1], 0.358427, 1e-6);
  choice_probabilities(scenario, p, 1, 0.5, 0.3, probs);
  EXPECT_NEAR(probs[0], 0.200656, 1e-6);
  EXPECT_NEAR(probs[1], 0.799344, 1e-6);
  // Own judgement, ρ = 0.9, λ = 2, κ = 1, w = 0.8, s = 0.6, t = 0.5: E R = (−4.8, −2), Δ = 2.8 against "alone",
  // g = 2/(1 + e^5.6) = 0.00736848, f = 0.45·g, q_alone = 1/(1 + e^2.8) = 0.0573242: P(alone) = 0.0604499.
  Participant own = person(0.8, 1.0);
  own.model = study::ParticipantModel::own_judgement;
  own.follow_rate = 0.9;
  own.discount_slope = 2.0;
  choice_probabilities(scenario, own, 0, 0.5, 0.6, probs);
  EXPECT_NEAR(probs[0], 0.0604499, 1e-7);
  // λ = 0 is the model without the discount, exactly.
  own.discount_slope = 0.0;
  Participant plain = person(0.8, 1.0);
  plain.model = study::ParticipantModel::own_judgement;
  plain.follow_rate = 0.9;
  std::vector<double> other(2);
  choice_probabilities(scenario, own, 0, 0.5, 0.6, probs);
  choice_probabilities(scenario, plain, 0, 0.5, 0.6, other);
  EXPECT_EQ(probs, other);
}

// logit(0.3) + 0.5·1 = −0.347298: the participant reads 1/(1 + e^0.347298) = 0.414038.
TEST(ModelFamily, PerceivedScanByHand) {
  EXPECT_NEAR(perceived_scan(0.3, 0.5, 1.0), 0.414038, 1e-6);
  EXPECT_DOUBLE_EQ(perceived_scan(0.3, 0.0, 5.0), 0.3);
  EXPECT_NEAR(perceived_scan(0.3, 2.0, 0.0), 0.3, 1e-12);
  EXPECT_LT(perceived_scan(0.3, 0.5, -1.0), 0.3);
}

// The judging weight decides success (hence trust) and the choosing weight the choices; the stated weight (the
// slider) is what the score uses. A population with every family key at its default draws exactly as before.
TEST(ModelFamily, ThreeWeightsAreDrawnAroundTheStatedOneAndDefaultsChangeNothing) {
  study::Study st = study::preset("exp2");
  const StudyRunner plain(st);
  study::Study shifted = st;
  shifted.population.choice_weight_shift = -0.3;
  shifted.population.judge_weight_shift = 0.1;
  shifted.population.judge_weight_sd = 0.05;
  const StudyRunner family(shifted);
  int judged_differently = 0;
  for (int i = 0; i < 8; ++i) {
    Rng a = Rng::derive(7, {static_cast<std::uint64_t>(i), 1}), b = a;
    const Participant p = plain.sampler().sample(a), q = family.sampler().sample(b);
    EXPECT_EQ(p.weights, q.weights) << i;  // the stated (true) weight is the same draw
    EXPECT_EQ(p.kappa, q.kappa);
    EXPECT_TRUE(p.choice_weights.empty());
    EXPECT_EQ(&p.choosing(), &p.weights);
    ASSERT_EQ(q.choice_weights.size(), 2u);
    EXPECT_NEAR(q.choice_weights[0], std::clamp(q.weights[0] - 0.3, 0.0, 1.0), 1e-12);
    EXPECT_NEAR(q.choice_weights[0] + q.choice_weights[1], 1.0, 1e-12);
    judged_differently += std::abs(q.judge_weights[0] - std::clamp(q.weights[0] + 0.1, 0.0, 1.0)) > 1e-9;
  }
  EXPECT_GT(judged_differently, 0);  // the judging weight has its own noise
  // Choosing with a weight shifted towards time, the participants go in alone more and lose health the slider
  // values: the score falls.
  double plain_perf = 0.0, shifted_perf = 0.0;
  for (int i = 0; i < 6; ++i) {
    plain_perf += plain.run_participant(i, 3, false).missions[0].performance;
    shifted_perf += family.run_participant(i, 3, false).missions[0].performance;
  }
  EXPECT_LT(shifted_perf, plain_perf);
  // Defaults: the stored text and the written study file do not mention the family's keys.
  for (const bool operational : {true, false}) {
    EXPECT_EQ(study::to_toml(st, operational).find("weight_shift"), std::string::npos);
    EXPECT_EQ(study::to_toml(st, operational).find("discount_slope"), std::string::npos);
  }
  const study::Study back = study::parse_study(study::to_toml(shifted), "x.toml");
  EXPECT_DOUBLE_EQ(back.population.choice_weight_shift, -0.3);
  EXPECT_DOUBLE_EQ(back.population.judge_weight_sd, 0.05);
  try {
    study::parse_study("[population]\nscan_noise_sd = -1\n", "f.toml");
    ADD_FAILURE() << "a negative scan noise passed";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("population.scan_noise_sd"), std::string::npos) << e.what();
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
  set_parameter(truth, "population.follow_rate", 0.35);
  set_parameter(truth, "layout.scan_a", 9.0);
  const auto targets = as_targets(simulate_moments(truth, 24, 5, 1), 24);

  CalibrateOptions o;
  o.parameters = {{"population.follow_rate", 0.0, 1.0}, {"layout.scan_a", 1.0, 30.0}};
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

// Recovery of the model family's parameters from a table simulated by other participants (another seed): the
// estimate differs from the truth by the sampling error, which its SE must cover.
TEST(Calibrate, RecoversTheFamilysParametersWithinTheirStandardErrors) {
  study::Study base = study::preset("exp2");  // the uniform prior: the robot and the participants disagree
  base.sites = 10;
  base.layout.sites = 10;
  base.population.kappa = study::Distribution::constant(3.0);
  study::Study truth = base;
  set_parameter(truth, "population.discount_slope", 1.2);
  set_parameter(truth, "population.choice_weight_shift", -0.2);
  const auto targets = as_targets(simulate_moments(truth, 60, 11, 1), 60);

  // D is steep and not convex in the shift (a local minimum near shift 0, slope 0): start inside the basin.
  set_parameter(base, "population.discount_slope", 0.8);
  set_parameter(base, "population.choice_weight_shift", -0.1);
  CalibrateOptions o;
  o.parameters = {{"population.discount_slope", 0.0, 3.0}, {"population.choice_weight_shift", -0.5, 0.3}};
  o.participants = 60;
  o.seed = 4;  // other participants than the target's: the estimate is off by the sampling error
  o.max_evaluations = 50;
  const CalibrationResult r = calibrate(base, targets, o);
  ASSERT_EQ(r.se.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const double truth_value = i == 0 ? 1.2 : -0.2;
    ASSERT_TRUE(std::isfinite(r.se[i])) << r.parameters[i].name;
    EXPECT_LT(r.se[i], 0.25 * (r.parameters[i].hi - r.parameters[i].lo)) << r.parameters[i].name;
    EXPECT_LT(std::abs(r.values[i] - truth_value), 2.0 * r.se[i])
        << r.parameters[i].name << " " << r.values[i] << " se " << r.se[i];
  }
  EXPECT_DOUBLE_EQ(r.fitted.population.discount_slope, r.values[0]);
}

TEST(Calibrate, SameSeedSameFitAndThreadsDoNotMatter) {
  study::Study truth = small_study();
  set_parameter(truth, "population.follow_rate", 0.5);
  const auto targets = as_targets(simulate_moments(truth, 12, 9, 1), 30);
  CalibrateOptions o;
  o.parameters = {{"population.follow_rate", 0.0, 1.0}};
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

// The trust-fit memo shared by a calibration's evaluations changes no moment, whatever the thread count, and is
// used across studies that differ in a participant parameter (their robots see the same reports until a choice
// differs).
TEST(Calibrate, SharedTrustFitsChangeNoMoment) {
  study::Study a = small_study(), b = small_study();
  set_parameter(b, "population.follow_rate", 0.6);
  const auto cache = std::make_shared<TrustFitCache>();
  const auto text = [](const std::vector<Moment>& ms) {
    std::string o;
    char bits[96];
    for (const auto& m : ms)
      o += m.measure + m.strategy + (std::snprintf(bits, sizeof bits, " %a %a\n", m.mean, m.sd), bits);
    return o;
  };
  for (const auto* st : {&a, &b}) {
    const auto plain = text(simulate_moments(*st, 16, 3, 1));
    EXPECT_EQ(text(simulate_moments(*st, 16, 3, 2, cache)), plain);
    EXPECT_EQ(text(simulate_moments(*st, 16, 3, 1, cache)), plain);
  }
  EXPECT_GT(cache->hits(), cache->size());  // b's robots reuse a's fits, and the repeats reuse everything
}

// Multi-start: the first start is the study's values, the others seeded draws inside the bounds; the fit goes on
// from the best and ends no worse; the same for a seed whatever the thread count.
TEST(Calibrate, MultiStartIsSeededAndEndsNoWorseThanItsBestStart) {
  study::Study truth = small_study();
  set_parameter(truth, "population.follow_rate", 0.4);
  const auto targets = as_targets(simulate_moments(truth, 12, 9, 1), 30);
  CalibrateOptions o;
  o.parameters = {{"population.follow_rate", 0.0, 1.0}, {"layout.scan_a", 1.0, 30.0}};
  o.participants = 12;
  o.seed = 2;
  o.max_evaluations = 10;
  o.starts = 3;
  o.standard_errors = false;
  const CalibrationResult r = calibrate(small_study(), targets, o);
  ASSERT_EQ(r.starts.size(), 3u);
  // The study's values, follow_rate 1 moved 10 % of its bounds inside (a simplex on a bound collapses), scan_a 4.
  EXPECT_DOUBLE_EQ(r.starts[0].values[0], 0.9);
  EXPECT_DOUBLE_EQ(r.starts[0].values[1], 4.0);
  double best = r.starts[0].distance;
  for (const auto& st : r.starts) {
    best = std::min(best, st.distance);
    for (std::size_t i = 0; i < 2; ++i) {
      const auto& p = o.parameters[i];
      EXPECT_GE(st.values[i], p.lo + 0.1 * (p.hi - p.lo) - 1e-12);
      EXPECT_LE(st.values[i], p.lo + 0.9 * (p.hi - p.lo) + 1e-12);
    }
  }
  EXPECT_NE(r.starts[1].values, r.starts[2].values);
  EXPECT_LE(r.distance, best);  // no early participants: the last stage goes on from the best start's optimum
  EXPECT_GT(r.evaluations, o.max_evaluations);  // a first stage per further start
  o.threads = 2;
  const CalibrationResult two = calibrate(small_study(), targets, o);
  EXPECT_EQ(two.values, r.values);
  ASSERT_EQ(two.starts.size(), 3u);
  for (std::size_t s = 0; s < 3; ++s) EXPECT_EQ(two.starts[s].distance, r.starts[s].distance);
  o.starts = 0;
  EXPECT_THROW(calibrate(small_study(), targets, o), InvalidInput);
}

// A profile point is the distance of the fitted study with that one value changed; the bootstrap's SE is the SD of
// its refits, the same for a seed whatever the thread count.
TEST(Calibrate, ProfilesAndBootstrap) {
  study::Study truth = small_study();
  set_parameter(truth, "population.follow_rate", 0.5);
  const auto targets = as_targets(simulate_moments(truth, 12, 9, 1), 30);
  CalibrateOptions o;
  o.parameters = {{"population.follow_rate", 0.0, 1.0}, {"layout.scan_a", 1.0, 30.0}};
  o.participants = 12;
  o.seed = 2;
  o.max_evaluations = 6;
  o.profile_points = 3;
  o.bootstrap = 3;
  o.bootstrap_evaluations = 4;
  const CalibrationResult r = calibrate(small_study(), targets, o);
  ASSERT_EQ(r.profiles.size(), 2u);
  EXPECT_EQ(r.profiles[1].parameter, "layout.scan_a");
  EXPECT_EQ(r.profiles[1].values, (std::vector<double>{1.0, 15.5, 30.0}));
  for (std::size_t j = 0; j < 3; ++j) {
    study::Study at = r.fitted;
    set_parameter(at, "layout.scan_a", r.profiles[1].values[j]);
    EXPECT_DOUBLE_EQ(r.profiles[1].distances[j], distance(compare(targets, simulate_moments(at, 12, 2, 1)))) << j;
  }
  ASSERT_EQ(r.bootstrap.size(), 3u);
  for (std::size_t i = 0; i < 2; ++i) {
    double mean = 0.0, ss = 0.0;
    for (const auto& b : r.bootstrap) mean += b[i] / 3.0;
    for (const auto& b : r.bootstrap) ss += (b[i] - mean) * (b[i] - mean);
    EXPECT_NEAR(r.se[i], std::sqrt(ss / 2.0), 1e-12);
  }
  EXPECT_NE(r.se_method.find("parametric bootstrap (3 refits"), std::string::npos) << r.se_method;
  o.threads = 2;
  const CalibrationResult two = calibrate(small_study(), targets, o);
  EXPECT_EQ(two.bootstrap, r.bootstrap);
  EXPECT_EQ(profiles_csv(two), profiles_csv(r));
}

TEST(Calibrate, AParameterTheStudyCannotTakeIsAnError) {
  CalibrateOptions o;
  o.parameters = {{"population.follow_rate", 0.0, 1.0}};
  const std::vector<TargetRow> targets{{"agreements", "non-learner", 30, 4, 30, true}};
  EXPECT_THROW(calibrate(study::preset("exp1"), targets, o), InvalidInput);  // the disuse population has no ρ
  o.parameters = {{"layout.scan_a", 5.0, 2.0}};
  EXPECT_THROW(calibrate(small_study(), targets, o), InvalidInput);
  EXPECT_THROW(default_bounds("charisma"), InvalidInput);
}

// Parameters once (params.hpp): every calibratable path and its bounds come from the descriptors; a key is not a
// path, and the error lists the paths.
TEST(Calibrate, ParametersAreLookedUpByTheirDescriptorsPath) {
  for (const auto& param : study::study_params()) {
    const auto& names = calibration_parameters();
    const bool listed = std::find(names.begin(), names.end(), param.path()) != names.end();
    EXPECT_EQ(listed, param.search.has_value()) << param.path();
    if (listed) {
      EXPECT_EQ(default_bounds(param.path()).lo, param.search->lo);
      EXPECT_EQ(default_bounds(param.path()).hi, param.search->hi);
    }
  }
  EXPECT_EQ(parameter_range("population.follow_rate").hi, 1.0);  // the distribution descriptor's draws
  EXPECT_EQ(parameter_range("layout.scan_a").lo, layout_range::scan.lo);
  try {
    (void)default_bounds("kappa");
    ADD_FAILURE() << "a key instead of a path passed";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--fit: 'kappa' is not a calibratable parameter ("), std::string::npos) << what;
    EXPECT_NE(what.find("population.kappa, "), std::string::npos) << what;
    EXPECT_NE(what.find("layout.threat_fraction"), std::string::npos) << what;
  }
  study::Study s = study::preset("exp1");
  set_parameter(s, "population.health_weight", 0.7);  // a beta keeps its concentration
  EXPECT_EQ(s.population.health_weight.kind, study::Distribution::Kind::beta);
  EXPECT_DOUBLE_EQ(s.population.health_weight.a, 0.7);
  EXPECT_DOUBLE_EQ(s.population.health_weight.b, study::Study{}.population.health_weight.b);
  set_parameter(s, "population.kappa", 2.0);  // a constant stays one
  EXPECT_DOUBLE_EQ(get_parameter(s, "population.kappa"), 2.0);
  s.population.weights = study::WeightsDistribution{{0.8, 0.2}, 10.0};
  EXPECT_THROW(set_parameter(s, "population.health_weight", 0.7), InvalidInput);  // not drawn: weights are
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
  EXPECT_EQ(error_of(header + "agreements,non-learner,36,3\n"), "t.csv row 2: 4 fields, but the header has 5");
  EXPECT_NE(error_of(header + "\"agreements,non-learner,36,3,30\n").find("t.csv"), std::string::npos);  // open quote
  EXPECT_NE(error_of(header + "workload,non-learner,36,3,30\n").find("no row of a simulated measure"),
            std::string::npos);
  const auto rows =
      parse_targets(header + "workload,non-learner,36,3,30\nagreements,non-learner,36.03,3.72,30\r\n", "t.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_FALSE(rows[0].simulated);
  EXPECT_TRUE(rows[1].simulated);
  EXPECT_EQ(rows[1].n, 30);
  EXPECT_DOUBLE_EQ(rows[1].sd, 3.72);
  // The CSV of RFC 4180 (libs/stats' reader): quoted fields, spaces around a number, blank lines.
  const auto quoted = parse_targets(header + "\"agreements\",\"non-learner\", 36.5 ,\"3.5\",30\n\n", "q.csv");
  ASSERT_EQ(quoted.size(), 1u);
  EXPECT_EQ(quoted[0].strategy, "non-learner");
  EXPECT_DOUBLE_EQ(quoted[0].mean, 36.5);
  EXPECT_DOUBLE_EQ(quoted[0].sd, 3.5);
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
  // With the simulation's own error (n_sim = 100, sd_sim = 1): √(4/25 + 1/100) = √0.17; √(4/48 + 1/198).
  EXPECT_NEAR(fit[0].z_mean, 0.8 / std::sqrt(0.17), 1e-12);
  EXPECT_NEAR(fit[0].z_sd, -1.0 / std::sqrt(4.0 / 48.0 + 1.0 / 198.0), 1e-12);
  EXPECT_NEAR(distance(fit), fit[0].z_mean * fit[0].z_mean + fit[0].z_sd * fit[0].z_sd, 1e-12);
}

}  // namespace

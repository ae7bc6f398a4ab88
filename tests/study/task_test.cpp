// The task of a study file (libs/study task.hpp; docs/scenarios.md): the example studies' tables read, round-trip
// and make the core's m × n scenario; the paper's task is exactly search_and_threat; the population's Dirichlet
// weights and the simulated points allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "tava/core/error.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/experiment.hpp"
#include "tava/study/study.hpp"

namespace {

using namespace tava;

const std::string kExamples = std::string(TAVA_STUDY_TESTS_DIR) + "/../../examples/studies/";

TEST(Task, TheThreeByThreeExampleReadsAsWritten) {
  const study::Study s = study::load_study(kExamples + "drone-battery.toml");
  ASSERT_TRUE(s.task_tables.has_value());
  const study::Task& t = *s.task_tables;
  EXPECT_EQ(t.objective_ids(), (std::vector<std::string>{"health", "time", "battery"}));
  ASSERT_EQ(t.num_actions(), 3);
  EXPECT_EQ(t.actions[1].id, "drone");
  EXPECT_EQ(t.actions[1].label, "Send the drone in first");
  EXPECT_EQ(t.actions[2].wait_s, 8.0);
  EXPECT_EQ(t.objectives[2].unit, "%");
  EXPECT_TRUE(t.objectives[2].floored);
  EXPECT_EQ(t.objectives[1].display, "clock");
  const Scenario sc = s.scenario();
  EXPECT_EQ(sc.num_objectives(), 3);
  EXPECT_EQ(sc.num_actions(), 3);
  EXPECT_EQ(sc.model_cost(0, 1, 1), 4.0);  // health, threat, drone
  EXPECT_EQ(sc.model_cost(2, 0, 2), 6.0);  // battery, no threat, armored robot
  EXPECT_EQ(sc.objectives()[1].world_cost[1][2], 35.0);
  // R(D = 1, drone) at w = (0.5, 0.3, 0.2): −(0.5·4 + 0.3·4 + 0.2·4) = −4.
  const Weights w{0.5, 0.3, 0.2};
  EXPECT_NEAR(sc.reward(w, 1, 1), -4.0, 1e-12);
  ASSERT_TRUE(s.population.weights.has_value());
  EXPECT_EQ(s.population.weights->mean, (std::vector<double>{0.6, 0.2, 0.2}));
}

TEST(Task, RoundTripsThroughTheStudyFile) {
  for (const char* name : {"drone", "battery", "drone-battery", "balanced"}) {
    const study::Study s = study::load_study(kExamples + name + ".toml");
    const std::string text = study::to_toml(s);
    const study::Study back = study::parse_study(text, "back.toml");
    EXPECT_EQ(back.task_tables, s.task_tables) << name;
    EXPECT_EQ(back.population.weights, s.population.weights) << name;
    EXPECT_EQ(study::to_toml(back), text) << name;
    if (s.task_tables) {  // the paper's keys are left out of a task's file
      EXPECT_EQ(text.find("health_cost"), std::string::npos) << name;
      EXPECT_EQ(text.find("[world]"), std::string::npos) << name;
      EXPECT_EQ(text.find("deploy_wait_s"), std::string::npos) << name;
    }
  }
}

TEST(Task, ThePapersTaskIsSearchAndThreat) {
  study::Study s = study::preset("exp2");
  s.costs.health_cost = 7.0, s.costs.deploy_time_s = 11.0, s.testbed.deploy_wait_s = 3.0;
  const study::Task t = s.task();
  EXPECT_FALSE(s.task_tables.has_value());
  EXPECT_EQ(t.objective_ids(), (std::vector<std::string>{"health", "time"}));
  ASSERT_EQ(t.num_actions(), 2);
  EXPECT_EQ(t.actions[1].id, "armored_robot");
  EXPECT_EQ(t.actions[1].wait_s, 3.0 + s.testbed.search_wait_s);  // the deploy, then the search
  const Scenario a = t.scenario(), b = search_and_threat(s.costs);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(a.objectives()[k].model_cost, b.objectives()[k].model_cost);
    EXPECT_EQ(a.objectives()[k].world_cost, b.objectives()[k].world_cost);
    EXPECT_EQ(a.objectives()[k].budget, b.objectives()[k].budget);
    EXPECT_EQ(a.objectives()[k].floored, b.objectives()[k].floored);
  }
  EXPECT_EQ(b.objectives()[1].world_cost[0][1], 31.0);  // 20 s search + 11 s deploy
}

// Schema::reports_used, the one rule of the data and the report: the amount used, not left, only in the paper's
// time columns (time_used_s, time_s).
TEST(Task, OnlyThePapersTimeColumnsHoldTheAmountUsed) {
  const study::Schema schema;
  EXPECT_FALSE(schema.reports_used(0));
  EXPECT_TRUE(schema.reports_used(1));
  const study::Schema three(std::vector<std::string>{"health", "time", "battery"});
  for (std::size_t k = 0; k < 3; ++k) EXPECT_FALSE(three.reports_used(k)) << k;
  const study::Schema swapped(std::vector<std::string>{"time", "health"});
  EXPECT_FALSE(swapped.reports_used(0));
  EXPECT_FALSE(swapped.reports_used(1));
}

TEST(Task, AnExperimentOfATaskHasItsGridAndPrior) {
  const study::Experiment e(study::load_study(kExamples + "drone-battery.toml"));
  EXPECT_EQ(e.prior()->grid().size(), 231u);  // C(22, 2) points at step 0.05
  const Weights mean = e.prior()->mean();
  for (double w : mean) EXPECT_NEAR(w, 1.0 / 3.0, 1e-12);
}

// Dirichlet(c · mean): each sample on the simplex, the sample mean near `mean`, the variance of weight k near
// mean_k (1 − mean_k) / (c + 1).
TEST(Task, PopulationWeightsAreDirichlet) {
  const study::WeightsDistribution d{{0.6, 0.3, 0.1}, 9.0};
  Rng rng(7);
  const int n = 40000;
  double sum[3] = {}, sq[3] = {};
  for (int i = 0; i < n; ++i) {
    const Weights w = d.sample(rng);
    ASSERT_EQ(w.size(), 3u);
    EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-12);
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(w[k], 0.0);
      sum[k] += w[k], sq[k] += w[k] * w[k];
    }
  }
  for (int k = 0; k < 3; ++k) {
    const double mean = sum[k] / n, var = sq[k] / n - mean * mean;
    const double expected_var = d.mean[k] * (1 - d.mean[k]) / (d.concentration + 1);
    EXPECT_NEAR(mean, d.mean[k], 4 * std::sqrt(expected_var / n)) << k;
    EXPECT_NEAR(var, expected_var, 0.05 * expected_var) << k;
  }
  // Two objectives: the Beta of the first weight, the same draws as population.health_weight's.
  const study::WeightsDistribution two{{0.8, 0.2}, 10.0};
  Rng r1(3), r2(3);
  const Weights w = two.sample(r1);
  EXPECT_EQ(w[0], study::Distribution::beta(0.8, 10.0).sample(r2));
  EXPECT_EQ(w[1], 1.0 - w[0]);
}

}  // namespace

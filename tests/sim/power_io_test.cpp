// Known answers and round trips of what `tava power`, `tava merge` and `tava simulate` used to do in the
// commands: replications.csv, the merge of power shards, power.csv, the summary of the simulated measures
// (the study-level pieces they rest on, the measures of Table 1 and the atomic file writer: tests/study).
#include <gtest/gtest.h>

#include <cmath>

#include "tava/core/error.hpp"
#include "tava/sim/power.hpp"
#include "tava/sim/summary.hpp"
#include "tava/study/measures.hpp"
#include "tava/study/study.hpp"

namespace {

using namespace tava;

sim::ReplicationResult result(int n, int replication, const std::string& measure, double F, double p, bool gg,
                              std::vector<double> pairwise) {
  sim::ReplicationResult r;
  r.participants = n, r.replication = replication, r.measure = measure, r.F = F, r.p = p, r.corrected = gg;
  r.pairwise_p = std::move(pairwise);
  return r;
}

void expect_same(const std::vector<sim::ReplicationResult>& a, const std::vector<sim::ReplicationResult>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].participants, b[i].participants) << i;
    EXPECT_EQ(a[i].replication, b[i].replication) << i;
    EXPECT_EQ(a[i].measure, b[i].measure) << i;
    EXPECT_EQ(a[i].F, b[i].F) << i;
    EXPECT_EQ(a[i].p, b[i].p) << i;
    EXPECT_EQ(a[i].corrected, b[i].corrected) << i;
    EXPECT_EQ(a[i].pairwise_p, b[i].pairwise_p) << i;
  }
}

study::Study small_study() {
  study::Study s = study::preset("exp2");
  s.sites = 8;
  s.layout.sites = 8;
  return s;
}

TEST(Replications, CsvKnownAnswer) {
  const study::Study st = study::preset("exp2");
  ASSERT_EQ(sim::strategy_pairs(st),
            (std::vector<std::string>{"non-learner vs non-adaptive-learner", "non-learner vs adaptive-learner",
                                      "non-adaptive-learner vs adaptive-learner"}));
  const std::vector<sim::ReplicationResult> results = {
      result(12, 0, "average_trust", 3.25, 0.0123456789012, false, {0.5, 1.0, 0.001}),
      result(12, 0, "agreements", HUGE_VAL, 0.0, true, {0.0, 0.25, 1.0}),
  };
  EXPECT_EQ(sim::replications_csv(st, results),
            "participants,replication,measure,F,p,gg_corrected,p_bonferroni_1,p_bonferroni_2,p_bonferroni_3\n"
            "12,1,average_trust,3.25,0.0123456789,0,0.5,1,0.001\n"
            "12,1,agreements,inf,0,1,0,0.25,1\n");
}

TEST(Replications, CsvRoundTripsWhatRunPowerGives) {
  const sim::StudyRunner runner(small_study());
  sim::PowerOptions o;
  o.participants = {4, 5};
  o.replications = 3;
  o.seed = 11;
  o.threads = 2;
  const auto results = sim::run_power(runner, o);
  const std::string csv = sim::replications_csv(runner.study(), results);
  const auto back = sim::parse_replications(csv, "replications.csv");
  ASSERT_EQ(back.size(), results.size());
  EXPECT_EQ(sim::replications_csv(runner.study(), back), csv) << "written, read and written again: the same bytes";
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].participants, results[i].participants);
    EXPECT_EQ(back[i].replication, results[i].replication);
    EXPECT_EQ(back[i].measure, results[i].measure);
    EXPECT_EQ(back[i].corrected, results[i].corrected);
    EXPECT_NEAR(back[i].p, results[i].p, 1e-9 * std::max(1.0, results[i].p));  // 10 significant digits
  }
}

TEST(Replications, ParseErrorsAreBadInputNamingTheFile) {
  try {
    (void)sim::parse_replications("participants,replication\n1,1\n", "shard-2/replications.csv");
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("shard-2/replications.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'measure'"), std::string::npos) << e.what();
    EXPECT_EQ(e.exit_code(), 2);
  }
}

TEST(Replications, MergedShardsEqualTheUnshardedRun) {
  const sim::StudyRunner runner(small_study());
  sim::PowerOptions o;
  o.participants = {5, 4};  // not sorted: the merge keeps the order of --participants
  o.replications = 5;
  o.seed = 3;
  const auto whole = sim::run_power(runner, o);
  std::vector<std::vector<sim::ReplicationResult>> shards;
  for (const auto& [first, last] : std::vector<std::pair<int, int>>{{3, 5}, {0, 1}, {1, 3}}) {  // shards in any order
    o.first_replication = first, o.last_replication = last;
    shards.push_back(
        sim::parse_replications(sim::replications_csv(runner.study(), sim::run_power(runner, o)), "shard"));
  }
  const auto merged = sim::merge_replications(shards, {5, 4});
  expect_same(sim::parse_replications(sim::replications_csv(runner.study(), whole), "whole"), merged);
  EXPECT_EQ(sim::replications_csv(runner.study(), merged), sim::replications_csv(runner.study(), whole));
}

TEST(Replications, MergeOrdersByParticipantsReplicationMeasure) {
  const auto merged = sim::merge_replications(
      {{result(8, 1, "performance", 1, 0.5, false, {}), result(6, 0, "agreements", 1, 0.5, false, {})},
       {result(6, 0, "average_trust", 1, 0.5, false, {}), result(8, 0, "end_trust", 1, 0.5, false, {})}},
      {8, 6});
  std::vector<std::string> order;
  for (const auto& r : merged)
    order.push_back(std::to_string(r.participants) + "/" + std::to_string(r.replication) + "/" + r.measure);
  EXPECT_EQ(order,
            (std::vector<std::string>{"8/0/end_trust", "8/1/performance", "6/0/average_trust", "6/0/agreements"}));
}

TEST(Power, CsvKnownAnswer) {
  const study::Study st = study::preset("exp2");
  const std::vector<sim::PowerCell> cells = {{12, "average_trust", 100, 0.83, {0.5, 0.25, 0.125}},
                                             {24, "performance", 100, 1.0, {0.0, 1.0, 1.0 / 3.0}}};
  EXPECT_EQ(
      sim::power_csv(st, cells),
      "participants,measure,replications,power,power non-learner vs non-adaptive-learner (Bonferroni),"
      "power non-learner vs adaptive-learner (Bonferroni),power non-adaptive-learner vs adaptive-learner (Bonferroni)\n"
      "12,average_trust,100,0.83,0.5,0.25,0.125\n"
      "24,performance,100,1,0,1,0.3333333333\n");
}

TEST(Power, MeasuresAreTheSimulatedOnesOfTable1) {
  EXPECT_EQ(sim::power_measures(), study::simulated_measures());
}

TEST(Measures, SummaryIsMeanAndSdPerStrategyInOrderOfAppearance) {
  sim::MeasureSummary s;
  const auto add = [&](const std::string& strategy, double trust, int agreements) {
    study::MissionRow row;
    row.strategy = strategy, row.average_trust = trust, row.end_trust = 1.0 - trust, row.agreements = agreements;
    row.performance = 10.0;
    s.add(row);
  };
  add("b", 0.2, 10), add("a", 0.5, 30), add("b", 0.4, 20), add("b", 0.6, 30);
  EXPECT_EQ(s.strategies(), (std::vector<std::string>{"b", "a"}));
  const auto b = s.cells("b");
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b[0].n, 3);
  EXPECT_NEAR(b[0].mean, 0.4, 1e-15);
  EXPECT_NEAR(b[0].sd, 0.2, 1e-15);
  EXPECT_NEAR(b[1].mean, 0.6, 1e-15);
  EXPECT_NEAR(b[2].mean, 20.0, 1e-12);
  EXPECT_NEAR(b[2].sd, 10.0, 1e-12);
  EXPECT_EQ(b[3].sd, 0.0);
  const auto a = s.cells("a");
  EXPECT_EQ(a[0].n, 1);
  EXPECT_EQ(a[0].sd, 0.0) << "one value: SD 0";
}

}  // namespace

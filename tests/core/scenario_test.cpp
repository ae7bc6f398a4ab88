// Rewards and expected rewards (model.md §2) of the search-and-threat scenario, H = C = 10.
#include "tava/core/scenario.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "reference.hpp"

namespace tava {
namespace {

using test::three_by_three;

TEST(SearchThreat, ShapeAndNames) {
  const Scenario sc = search_and_threat();
  EXPECT_EQ(sc.num_objectives(), 2);
  EXPECT_EQ(sc.num_actions(), 2);
  EXPECT_EQ(sc.objective_index("health"), 0);
  EXPECT_EQ(sc.objective_index("time"), 1);
  EXPECT_EQ(sc.objective_index("nope"), -1);
  // model costs: h(1, 0) = H = 10, h = 0 otherwise; c(1) = C = 10, c(0) = 0
  EXPECT_EQ(sc.model_cost(0, 0, 0), 0.0);
  EXPECT_EQ(sc.model_cost(0, 0, 1), 0.0);
  EXPECT_EQ(sc.model_cost(0, 1, 0), 10.0);
  EXPECT_EQ(sc.model_cost(0, 1, 1), 0.0);
  for (int D = 0; D < 2; ++D) {
    EXPECT_EQ(sc.model_cost(1, D, 0), 0.0);
    EXPECT_EQ(sc.model_cost(1, D, 1), 10.0);
  }
  // world: 5 points lost to an unprotected threat; 20 s plain search, +15 s with the armored robot
  EXPECT_EQ(sc.objectives()[0].world_cost[1][0], 5.0);
  EXPECT_EQ(sc.objectives()[0].world_cost[1][1], 0.0);
  EXPECT_EQ(sc.objectives()[0].world_cost[0][0], 0.0);
  EXPECT_EQ(sc.objectives()[1].world_cost[0][0], 20.0);
  EXPECT_EQ(sc.objectives()[1].world_cost[1][1], 35.0);
  EXPECT_EQ(sc.objectives()[0].budget, 100.0);
  EXPECT_EQ(sc.objectives()[1].budget, 25.0 * 60);
}

TEST(SearchThreat, RewardsByHand) {
  const Scenario sc = search_and_threat();
  const Weights w{0.8, 0.2};
  // R(D, a) = −w_h·h(D, a) − w_t·c(a)
  EXPECT_DOUBLE_EQ(sc.reward(w, 0, 0), 0.0);        // no threat, alone: no cost
  EXPECT_DOUBLE_EQ(sc.reward(w, 0, 1), -0.2 * 10);  // −2: robot time
  EXPECT_DOUBLE_EQ(sc.reward(w, 1, 0), -0.8 * 10);  // −8: unprotected threat
  EXPECT_DOUBLE_EQ(sc.reward(w, 1, 1), -0.2 * 10);  // −2
  const Weights health_only{1.0, 0.0}, time_only{0.0, 1.0};
  EXPECT_DOUBLE_EQ(sc.reward(health_only, 1, 0), -10.0);
  EXPECT_DOUBLE_EQ(sc.reward(health_only, 1, 1), 0.0);
  EXPECT_DOUBLE_EQ(sc.reward(time_only, 1, 0), 0.0);
  EXPECT_DOUBLE_EQ(sc.reward(time_only, 0, 1), -10.0);
}

TEST(SearchThreat, ExpectedRewardsByHand) {
  const Scenario sc = search_and_threat();
  double er[2];
  // E R(0) = −w_h·d·H = −0.8·0.3·10 = −2.4;  E R(1) = −w_t·C = −0.2·10 = −2
  sc.expected_rewards(Weights{0.8, 0.2}, 0.3, er);
  EXPECT_NEAR(er[0], -2.4, 1e-12);
  EXPECT_NEAR(er[1], -2.0, 1e-12);
  // w = (0.5, 0.5), d = 0.575: E R(0) = −0.5·0.575·10 = −2.875, E R(1) = −5
  sc.expected_rewards(Weights{0.5, 0.5}, 0.575, er);
  EXPECT_NEAR(er[0], -2.875, 1e-12);
  EXPECT_NEAR(er[1], -5.0, 1e-12);
  // d = 0 and d = 1
  sc.expected_rewards(Weights{0.3, 0.7}, 0.0, er);
  EXPECT_NEAR(er[0], 0.0, 1e-12);
  EXPECT_NEAR(er[1], -7.0, 1e-12);
  sc.expected_rewards(Weights{0.3, 0.7}, 1.0, er);
  EXPECT_NEAR(er[0], -3.0, 1e-12);
  EXPECT_NEAR(er[1], -7.0, 1e-12);
}

TEST(SearchThreat, CustomCosts) {
  SearchThreatCosts costs;
  costs.health_cost = 4.0;
  costs.time_cost = 7.0;
  const Scenario sc = search_and_threat(costs);
  double er[2];
  // E R(0) = −0.5·0.5·4 = −1, E R(1) = −0.5·7 = −3.5
  sc.expected_rewards(Weights{0.5, 0.5}, 0.5, er);
  EXPECT_NEAR(er[0], -1.0, 1e-12);
  EXPECT_NEAR(er[1], -3.5, 1e-12);
}

TEST(SearchThreat, ExpectedRewardMatchesReferenceEverywhere) {
  const Scenario sc = search_and_threat();
  Rng rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const auto w = test::random_simplex(rng, 2);
    const double d = rng.uniform();
    const auto ref = test::ref_expected(sc, w, d);
    double er[2];
    sc.expected_rewards(w, d, er);
    EXPECT_NEAR(er[0], ref[0], 1e-12);
    EXPECT_NEAR(er[1], ref[1], 1e-12);
    EXPECT_NEAR(er[0], -w[0] * d * 10.0, 1e-12);
    EXPECT_NEAR(er[1], -w[1] * 10.0, 1e-12);
  }
}

TEST(Scenario, ThreeObjectivesThreeActions) {
  const Scenario sc = three_by_three();
  EXPECT_EQ(sc.num_objectives(), 3);
  EXPECT_EQ(sc.num_actions(), 3);
  const Weights w{0.5, 0.3, 0.2};
  // R(1, drone) = −(0.5·4 + 0.3·3 + 0.2·6) = −(2 + 0.9 + 1.2) = −4.1
  EXPECT_NEAR(sc.reward(w, 1, 1), -4.1, 1e-12);
  // R(1, walk) = −(0.5·10 + 0 + 0.2·1) = −5.2;  R(0, walk) = 0
  EXPECT_NEAR(sc.reward(w, 1, 0), -5.2, 1e-12);
  EXPECT_NEAR(sc.reward(w, 0, 0), 0.0, 1e-12);
  // E R(walk) at d = 0.5: −2.6
  double er[3];
  sc.expected_rewards(w, 0.5, er);
  EXPECT_NEAR(er[0], -2.6, 1e-12);
  // drone: R(0, drone) = −(0 + 0.9 + 1.2) = −2.1, R(1, drone) = −4.1, so E R = −3.1
  EXPECT_NEAR(er[1], -3.1, 1e-12);
  // robot: −(0 + 0.3·10 + 0.2·2) = −3.4 with or without a threat
  EXPECT_NEAR(er[2], -3.4, 1e-12);
}

TEST(Scenario, ValidationNamesTheProblem) {
  Objective ok{"health", "points", 100.0, {{0, 0}, {10, 0}}, {{0, 0}, {5, 0}}};
  EXPECT_INVALID_INPUT(Scenario("s", {"only"}, {Objective{"h", "p", 1.0, {{0}, {1}}, {{0}, {1}}}}), "2 actions");
  EXPECT_INVALID_INPUT(Scenario("s", {"a", "b"}, {}), "objective");
  Objective bad_rows = ok;
  bad_rows.model_cost = {{0, 0}};
  EXPECT_INVALID_INPUT(Scenario("s", {"a", "b"}, {bad_rows}), "model cost", "2 rows");
  Objective bad_cols = ok;
  bad_cols.world_cost = {{0, 0}, {5}};
  EXPECT_INVALID_INPUT(Scenario("s", {"a", "b"}, {bad_cols}), "world cost");
  Objective nan_cost = ok;
  nan_cost.model_cost[1][0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_INVALID_INPUT(Scenario("s", {"a", "b"}, {nan_cost}), "nan");
  Objective bad_budget = ok;
  bad_budget.budget = 0.0;
  EXPECT_INVALID_INPUT(Scenario("s", {"a", "b"}, {bad_budget}), "budget");
}

TEST(Scenario, WeightAndActionValidation) {
  const Scenario sc = search_and_threat();
  EXPECT_NO_THROW(sc.validate_weights("w", Weights{0.25, 0.75}));
  EXPECT_INVALID_INPUT(sc.validate_weights("robot weights", Weights{1.0}), "robot weights", "2");
  EXPECT_INVALID_INPUT(sc.validate_weights("robot weights", Weights{1.2, -0.2}), "robot weights", "1.2", "[0, 1]");
  EXPECT_INVALID_INPUT(sc.validate_weights("robot weights", Weights{0.5, 0.6}), "robot weights", "sum");
  EXPECT_INVALID_INPUT(sc.validate_weights("w", Weights{std::numeric_limits<double>::quiet_NaN(), 0.5}), "nan");
  EXPECT_NO_THROW(sc.validate_action("action", 1));
  EXPECT_INVALID_INPUT(sc.validate_action("action", 2), "action", "2", "[0, 1]");
  EXPECT_INVALID_INPUT(sc.validate_action("action", -1), "action", "-1");
}

TEST(Error, FormatAndRange) {
  EXPECT_EQ(format_value(0.5), "0.5");
  EXPECT_EQ(format_value(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(format_value(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_NO_THROW(require_in_range("x", 1.0, 0.0, 1.0));
  EXPECT_INVALID_INPUT(require_in_range("weight", 1.2, 0.0, 1.0), "weight", "1.2", "[0, 1]");
  EXPECT_INVALID_INPUT(require_in_range("weight", std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0), "nan");
  EXPECT_EQ(StateError("x").exit_code(), 3);
}

TEST(Error, ExitCodesAreTheDocumentedNumbers) {
  EXPECT_EQ(InvalidInput("x").exit_code(), 2);
  EXPECT_EQ(StateError("x").exit_code(), 3);
  EXPECT_EQ(IoError("x").exit_code(), 74);
  EXPECT_EQ(Error("x", ExitCode::failure).exit_code(), 1);
  EXPECT_EQ(Error("x", ExitCode::software).exit_code(), 70);
  EXPECT_EQ(static_cast<int>(ExitCode::ok), 0);
  EXPECT_EQ(Error("x", 74).exit_code(), static_cast<int>(ExitCode::io)) << "the literal form stays the same";
}

}  // namespace
}  // namespace tava

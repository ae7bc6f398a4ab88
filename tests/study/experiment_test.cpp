// study::Experiment, the study compiled once for the simulator and the server: the same scenario, model,
// prior and layouts as the construction each of them made on its own before, and the agents it configures.
#include "tava/study/experiment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "tava/core/error.hpp"
#include "tava/study/prior_file.hpp"

namespace {

using namespace tava;

// What StudyRunner and Service each built from a study before Experiment held it.
struct OldConstruction {
  std::shared_ptr<const Scenario> scenario;
  ModelConfig model;
  std::shared_ptr<const WeightBelief> prior;
  std::string prior_name;
  std::vector<MissionLayout> layouts;
};

OldConstruction old_construction(const study::Study& study) {
  OldConstruction o;
  o.scenario = std::make_shared<const Scenario>(study.scenario());
  o.model = study.model;
  if (o.model.trust.estimation == TrustEstimation::maximum_a_posteriori) {
    const auto population = study::load_trust_population(study.population, o.model.trust.bounds);
    o.model.trust.prior = fit_population_prior(population.members, o.model.trust.bounds);
  }
  auto grid = std::make_shared<const WeightGrid>(o.scenario->num_objectives(), o.model.grid_step);
  o.prior = std::make_shared<const WeightBelief>(study::make_prior(study.prior, *o.scenario, grid));
  o.prior_name = study.prior == "uniform" || study.prior == "informed"
                     ? study.prior
                     : std::filesystem::path(study.prior).stem().string();
  LayoutOptions layout = study.layout;
  layout.sites = study.sites;
  for (std::uint64_t seed : study.layout_seeds) o.layouts.push_back(generate_layout(seed, layout));
  return o;
}

void expect_same(const study::Experiment& e, const OldConstruction& o) {
  const Scenario& a = *e.scenario();
  ASSERT_EQ(a.num_objectives(), o.scenario->num_objectives());
  for (int k = 0; k < a.num_objectives(); ++k) {
    EXPECT_EQ(a.objectives()[k].world_cost, o.scenario->objectives()[k].world_cost);
    EXPECT_EQ(a.objectives()[k].budget, o.scenario->objectives()[k].budget);
  }
  EXPECT_EQ(e.model().grid_step, o.model.grid_step);
  EXPECT_EQ(e.model().trust.prior.shape, o.model.trust.prior.shape);
  EXPECT_EQ(e.model().trust.prior.rate, o.model.trust.prior.rate);
  const auto p = e.prior()->probabilities(), q = o.prior->probabilities();
  EXPECT_EQ(std::vector<double>(p.begin(), p.end()), std::vector<double>(q.begin(), q.end()));
  EXPECT_EQ(e.prior_name(), o.prior_name);
  ASSERT_EQ(static_cast<std::size_t>(e.study().missions()), o.layouts.size());
  for (int m = 1; m <= e.study().missions(); ++m) {
    const MissionLayout& l = e.layout(m);
    const MissionLayout& k = o.layouts[static_cast<std::size_t>(m - 1)];
    EXPECT_EQ(l.seed, k.seed);
    EXPECT_EQ(l.prior_threat, k.prior_threat);
    EXPECT_EQ(l.after_scan, k.after_scan);
    EXPECT_EQ(l.threat, k.threat);
  }
}

TEST(Experiment, BuildsWhatTheSimulatorAndTheServerBuiltBefore) {
  for (const std::string name : {"exp1", "exp2"}) {
    SCOPED_TRACE(name);
    const study::Study s = study::preset(name);
    expect_same(study::Experiment(s), old_construction(s));
  }
  study::Study map = study::preset("exp2");
  map.model.trust.estimation = TrustEstimation::maximum_a_posteriori;
  const study::Experiment e(map);
  expect_same(e, old_construction(map));
  EXPECT_NE(e.model().trust.prior.rate, (std::array<double, 4>{0, 0, 0, 0}));  // fitted to the population
}

TEST(Experiment, KeepsTheLayoutSitesEqualToTheSites) {
  study::Study s = study::preset("exp2");
  s.sites = 12;
  s.layout.sites = 40;  // stale
  const study::Experiment e(s);
  EXPECT_EQ(e.study().layout.sites, 12);
  for (int m = 1; m <= e.study().missions(); ++m) EXPECT_EQ(e.layout(m).sites(), 12);
}

TEST(Experiment, StrategiesFollowTheLatinSquareRow) {
  const study::Experiment e(study::preset("exp2"));
  const auto& st = e.study();
  for (int row = 0; row < 7; ++row) {
    for (int m = 1; m <= st.missions(); ++m) {
      const auto& order = st.latin_square[static_cast<std::size_t>(row) % st.latin_square.size()];
      EXPECT_EQ(e.strategy(row, m), st.strategies[static_cast<std::size_t>(order[static_cast<std::size_t>(m - 1)])]);
    }
  }
  EXPECT_EQ(e.strategy(1, 1), st.strategies[1]);  // exp2's square: row 1 starts with strategy 1
}

TEST(Experiment, SessionConfigOfAMission) {
  const study::Experiment e(study::preset("exp2"));
  const Weights preference{0.7, 0.3};
  const SessionConfig learner = e.session_config(Strategy::adaptive_learner, 2, preference);
  EXPECT_EQ(learner.scenario, e.scenario());
  EXPECT_EQ(learner.prior, e.prior());
  EXPECT_EQ(learner.strategy, Strategy::adaptive_learner);
  EXPECT_FALSE(learner.robot_weights.has_value());  // the prior mean
  EXPECT_EQ(learner.prior_threats, e.layout(2).prior_threat);
  const SessionConfig aligned = e.session_config(Strategy::aligned, 3, preference);
  ASSERT_TRUE(aligned.robot_weights.has_value());
  EXPECT_EQ(*aligned.robot_weights, preference);
  EXPECT_EQ(aligned.prior_threats, e.layout(3).prior_threat);
  EXPECT_TRUE(e.session_config(Strategy::non_learner, 0, preference).prior_threats.empty());  // the caller's
  EXPECT_THROW((void)e.layout(4), InvalidInput);
  EXPECT_THROW((void)e.layout(0), InvalidInput);
}

// Each mission its own town (the paper's text says "a new town"), the same for every participant and restart.
TEST(Experiment, EachMissionHasItsOwnTownMap) {
  const study::Experiment e(study::preset("exp2"));
  const study::Experiment again(study::preset("exp2"));
  for (int m = 1; m <= 3; ++m) {
    const auto& route = e.route(m);
    ASSERT_EQ(route.size(), 40u);
    EXPECT_EQ(route, again.route(m));
    for (const auto& [x, y] : route) {
      EXPECT_TRUE(x > 0 && x < 1 && y > 0 && y < 1) << x << "," << y;
    }
    for (std::size_t i = 1; i < route.size(); ++i) {
      const double d = std::hypot(route[i].first - route[i - 1].first, route[i].second - route[i - 1].second);
      EXPECT_GT(d, 0.03) << "sites " << i << " and " << i + 1 << " of mission " << m << " overlap";
      EXPECT_LT(d, 0.45) << "the route jumps between sites " << i << " and " << i + 1;
    }
  }
  EXPECT_NE(e.route(1), e.route(2));
  EXPECT_NE(e.route(2), e.route(3));
  EXPECT_THROW((void)e.route(4), InvalidInput);
}

TEST(Experiment, AnInvalidStudyIsRefused) {
  study::Study s = study::preset("exp2");
  s.sites = 0;
  EXPECT_THROW(study::Experiment{s}, InvalidInput);
}

}  // namespace

// tava sweep's engine (sim/sweep.hpp): the grid, the keys and their ranges, seeds per cell, results that do not
// depend on threads or on which cells run together, the cell files, sweep.csv; tava power as the sweep over N.
#include "tava/sim/sweep.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tava/core/error.hpp"
#include "tava/sim/summary.hpp"
#include "tava/study/study.hpp"

namespace {

using namespace tava;

study::Study small_study() {
  study::Study s = study::preset("exp2");
  s.sites = 6;
  s.layout.sites = 6;
  return s;
}

std::string error_of(const std::string& text) {
  try {
    sim::parse_axis(text, small_study());
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(SweepAxis, ListsAndEvenlySpacedRanges) {
  const auto a = sim::parse_axis("population.kappa=0.1,0.5,2", small_study());
  EXPECT_EQ(a.key, "population.kappa");
  EXPECT_EQ(a.values, (std::vector<double>{0.1, 0.5, 2}));
  EXPECT_EQ(sim::parse_axis("model.gamma=0.8:0.9:3", small_study()).values, (std::vector<double>{0.8, 0.85, 0.9}));
  EXPECT_EQ(sim::parse_axis("model.gamma=0:1:5", small_study()).values, (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));
}

TEST(SweepAxis, ErrorsNameTheKeyTheValueAndTheRange) {
  EXPECT_NE(error_of("population.kapa=1").find("'population.kapa' is not a numeric key"), std::string::npos);
  EXPECT_NE(error_of("population.kapa=1").find("population.kappa"), std::string::npos);  // the choices listed
  EXPECT_NE(error_of("model.gamma=0.5,1.5").find("--vary model.gamma: 1.5 is outside [0, 1]"), std::string::npos);
  EXPECT_NE(error_of("model.gamma=0.5,x").find("--vary model.gamma: 'x' is not a number in [0, 1]"), std::string::npos);
  EXPECT_NE(error_of("model.gamma=0.5,0.5").find("0.5 is given twice"), std::string::npos);
  EXPECT_NE(error_of("model.gamma=0.2:0.1:3").find("HI 0.1 is not above LO 0.2"), std::string::npos);
  EXPECT_NE(error_of("model.gamma=0.1:0.2:1").find("N '1' is not an integer in [2, 1000]"), std::string::npos);
  EXPECT_NE(error_of("model.gamma").find("is not KEY=V1,V2"), std::string::npos);
  EXPECT_NE(error_of("prior=1").find("'prior' is not a numeric key"), std::string::npos);
}

TEST(SweepCells, FirstAxisSlowestSampleSizeFastest) {
  sim::SweepSpec spec;
  spec.axes = {{"population.kappa", {0.1, 0.2}}, {"model.gamma", {0.8, 0.9, 1.0}}};
  spec.participants = {4, 6};
  const auto cells = sim::sweep_cells(spec);
  ASSERT_EQ(cells.size(), 12u);
  EXPECT_EQ(cells[0].values, (std::vector<double>{0.1, 0.8}));
  EXPECT_EQ(cells[0].participants, 4);
  EXPECT_EQ(cells[1].participants, 6);
  EXPECT_EQ(cells[2].values, (std::vector<double>{0.1, 0.9}));
  EXPECT_EQ(cells[6].values, (std::vector<double>{0.2, 0.8}));
  EXPECT_EQ(cells[11].values, (std::vector<double>{0.2, 1.0}));
  EXPECT_EQ(cells[11].index, 11);
}

TEST(SweepSeeds, FromTheRootAndTheCellsValuesAlone) {
  sim::SweepSpec power;
  power.seed = 42;
  EXPECT_EQ(sim::cell_seed(power, sim::sweep_cells(power)[0]), 42u);  // no axes: tava power's seeds
  sim::SweepSpec a, b;
  a.axes = {{"population.kappa", {0.1, 0.5}}};
  b.axes = {{"population.kappa", {0.5}}};
  a.participants = b.participants = {4};
  const auto ca = sim::sweep_cells(a), cb = sim::sweep_cells(b);
  EXPECT_NE(sim::cell_seed(a, ca[0]), sim::cell_seed(a, ca[1]));
  EXPECT_EQ(sim::cell_seed(a, ca[1]), sim::cell_seed(b, cb[0]));  // 0.5 keeps its seed whatever else is swept
}

std::vector<std::string> run_all(const sim::SweepSpec& spec, const std::vector<sim::SweepCell>& cells, int threads) {
  std::vector<std::string> files(sim::sweep_cells(spec).size());
  sim::SweepRunOptions o;
  o.threads = threads;
  sim::run_sweep(small_study(), spec, cells, o, [&](sim::CellResult&& c) { files[c.cell.index] = sim::cell_json(c); });
  return files;
}

sim::SweepSpec small_spec() {
  sim::SweepSpec spec;
  spec.axes = {{"population.kappa", {0.1, 1.0}}};
  spec.participants = {3, 4};
  spec.replications = 3;
  spec.seed = 9;
  return spec;
}

TEST(RunSweep, SameCellsWhateverTheThreadsAndTheShares) {
  const auto spec = small_spec();
  const auto cells = sim::sweep_cells(spec);
  const auto one = run_all(spec, cells, 1);
  EXPECT_EQ(run_all(spec, cells, 3), one);
  const auto last = run_all(spec, {cells[3]}, 2);  // a share holding one cell
  EXPECT_EQ(last[3], one[3]);
  EXPECT_TRUE(last[0].empty());
  EXPECT_NE(one[0], one[2]);  // kappa changes the results
}

TEST(RunSweep, MomentsAreMeanAndSdOverEveryParticipantOfTheCell) {
  auto spec = small_spec();
  spec.replications = 2;
  const auto cells = sim::sweep_cells(spec);
  sim::CellResult got;
  sim::run_sweep(small_study(), spec, {cells[1]}, {}, [&](sim::CellResult&& c) { got = std::move(c); });
  const sim::StudyRunner runner(sim::cell_study(small_study(), spec, cells[1]));
  sim::MeasureSummary summary;
  for (int r = 0; r < 2; ++r) {
    const auto seed = Rng::derive(sim::cell_seed(spec, cells[1]), {4, static_cast<std::uint64_t>(r)}).next();
    for (int i = 0; i < 4; ++i)
      for (const auto& row : runner.run_participant(i, seed, false).missions) summary.add(row);
  }
  const auto& measures = sim::power_measures();
  ASSERT_EQ(got.moments.size(), summary.strategies().size() * measures.size());
  for (const auto& m : got.moments) {
    const auto at = std::find(measures.begin(), measures.end(), m.measure) - measures.begin();
    const auto expected = summary.cells(m.strategy)[at];
    EXPECT_EQ(m.n, 8) << m.strategy << " " << m.measure;
    EXPECT_NEAR(m.mean, expected.mean, 1e-12) << m.strategy << " " << m.measure;
    EXPECT_NEAR(m.sd, expected.sd, 1e-12) << m.strategy << " " << m.measure;
  }
  EXPECT_EQ(got.replications.size(), 2 * measures.size());
}

TEST(RunSweep, PowerIsTheSweepOverSampleSizes) {
  sim::PowerOptions o;
  o.participants = {3, 4};
  o.replications = 2;
  o.seed = 5;
  const auto power = sim::run_power(sim::StudyRunner(small_study()), o);
  sim::SweepSpec spec;
  spec.participants = o.participants;
  spec.replications = 2;
  spec.seed = 5;
  std::vector<sim::ReplicationResult> swept;
  sim::run_sweep(small_study(), spec, sim::sweep_cells(spec), {}, [&](sim::CellResult&& c) {
    if (c.cell.index == 1) swept.insert(swept.end(), c.replications.begin(), c.replications.end());
  });
  ASSERT_EQ(power.size(), 2 * swept.size());
  for (std::size_t i = 0; i < swept.size(); ++i) {
    const auto& p = power[swept.size() + i];  // the n = 4 half
    EXPECT_EQ(p.participants, 4);
    EXPECT_EQ(p.p, swept[i].p);
    EXPECT_EQ(p.F, swept[i].F);
    EXPECT_EQ(p.pairwise_p, swept[i].pairwise_p);
  }
}

TEST(RunSweep, AStopTakesNoFurtherWork) {
  const auto spec = small_spec();
  std::atomic<bool> stop{true};
  sim::SweepRunOptions o;
  o.stop = &stop;
  int reported = 0;
  sim::run_sweep(small_study(), spec, sim::sweep_cells(spec), o, [&](sim::CellResult&&) { ++reported; });
  EXPECT_EQ(reported, 0);
}

TEST(CellFile, RoundTripsExactlyWithAnInfiniteF) {
  sim::CellResult c;
  c.cell = {4, {0.1, 1.0 / 3.0}, 6};
  sim::ReplicationResult r;
  r.participants = 6, r.replication = 1, r.measure = "agreements", r.F = HUGE_VAL, r.p = 1e-300, r.corrected = true;
  r.pairwise_p = {0.1, 2.0 / 3.0};
  c.replications = {r};
  c.moments = {{"aligned", "agreements", 12, 7.0 / 3.0, 0.1}};
  const std::string text = sim::cell_json(c);
  const auto back = sim::parse_cell(text, "x.json");
  EXPECT_EQ(sim::cell_json(back), text);
  EXPECT_TRUE(std::isinf(back.replications[0].F));
  EXPECT_EQ(back.cell.values[1], 1.0 / 3.0);
  EXPECT_EQ(back.moments[0].mean, 7.0 / 3.0);
  EXPECT_EQ(sim::cell_file_name(4), "cell-000005.json");
  try {
    sim::parse_cell("{\"cell\": 1}", "cells/cell-000001.json");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("cells/cell-000001.json: not a sweep cell file"), std::string::npos);
  }
}

TEST(SweepCsv, KnownAnswer) {
  sim::SweepSpec spec;
  spec.axes = {{"population.kappa", {0.5}}};
  spec.participants = {6};
  spec.alpha = 0.05;
  sim::CellResult c;
  c.cell = {0, {0.5}, 6};
  const auto& measures = sim::power_measures();
  for (int rep = 0; rep < 3; ++rep) {
    for (const auto& m : measures) {
      sim::ReplicationResult r;
      r.replication = rep, r.measure = m, r.p = m == measures[0] ? 0.01 * (rep + 1) * (rep + 1) : 0.5;  // .01 .04 .09
      c.replications.push_back(r);
    }
  }
  c.moments = {{"non-learner", measures[0], 18, 1.5, 0.25}, {"aligned", measures[0], 18, 2, 0}};
  const std::string csv = sim::sweep_csv(spec, {c});
  EXPECT_EQ(csv,
            "cell,population.kappa,participants,replications,measure,strategy,n,mean,sd,p_median,power\n"
            "1,0.5,6,3," +
                measures[0] +
                ",non-learner,18,1.5,0.25,0.04,0.6666666667\n"
                "1,0.5,6,3," +
                measures[0] + ",aligned,18,2,0,0.04,0.6666666667\n");
}

}  // namespace

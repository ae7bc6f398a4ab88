// The world the participant sees (model.md §7): health is floored at 0 on the page and in the data, the
// time used is not; what a site costs is what the world lost, not the nominal cost once health is gone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "harness.hpp"
#include "tava/stats/csv.hpp"

using namespace harness;

namespace {

TEST(World, HealthNeverShowsOrStoresBelowZero) {
  // 25 threats at 5 points from 100, the participant always going in alone: −25 without the floor.
  tava::study::Study study = short_study(25);
  study.layout.threat_fraction = 1.0;
  study.layout.prior_threat = 1.0;
  TempDir dir;
  Server s(dir, study);
  const Reply enrolled = s.post("/api/studies/test-study/enroll", "", {{"recruitment", Json::object()}});
  ASSERT_EQ(enrolled.status, 200) << enrolled.text;
  const std::string token = enrolled.json["token"];
  pass_intro(s, token);
  ASSERT_EQ(s.post("/api/missions/1/start", token, {{"preference_health", 1.0}, {"initial_trust", 0.5}}).status, 200);
  for (int i = 1; i <= 25; ++i) {
    const std::string site = "/api/missions/1/sites/" + std::to_string(i);
    const Reply prompt = s.get(site, token);
    ASSERT_EQ(prompt.status, 200) << prompt.text;
    EXPECT_EQ(prompt.json["health"], std::max(0.0, 100.0 - 5.0 * (i - 1))) << "site " << i;
    const Reply outcome = s.post(site + "/choice", token, {{"action", 0}, {"decision_ms", 10}});
    ASSERT_EQ(outcome.status, 200) << outcome.text;
    EXPECT_EQ(outcome.json["threat"], 1);
    EXPECT_EQ(outcome.json["health"], std::max(0.0, 100.0 - 5.0 * i)) << "site " << i;
    EXPECT_EQ(outcome.json["health_lost"], i <= 20 ? 5.0 : 0.0) << "site " << i;
    EXPECT_EQ(outcome.json["time_s"], 20.0 * i) << "the time used is not floored";
    ASSERT_EQ(s.post(site + "/trust", token, {{"trust_report", 0.5}}).status, 200);
  }
  const Json q = {
      {"muir", {50, 60, 70, 80, 90, 40, 30, 20, 10}},
      {"reliance", {1, 2, 3, 4, 5, 6}},
      {"tlx", {{"mental", 40}, {"temporal", 30}, {"performance", 80}, {"effort", 50}, {"frustration", 20}}}};
  ASSERT_EQ(s.post("/api/missions/1/questionnaire", token, q).status, 200);

  const auto missions = tava::stats::parse_csv(s.csv("missions.csv"), "missions.csv");
  ASSERT_EQ(missions.num_rows(), 1u);
  EXPECT_EQ(missions.number(0, missions.column("end_health")), 0.0);
  EXPECT_EQ(missions.number(0, missions.column("performance")), 0.0);  // preference 1: 100 % weight on health
  const auto trials = tava::stats::parse_csv(s.csv("trials.csv"), "trials.csv");
  ASSERT_EQ(trials.num_rows(), 25u);
  for (std::size_t r = 0; r < trials.num_rows(); ++r) {
    EXPECT_GE(trials.number(r, trials.column("health")), 0.0) << "row " << r;
  }
  EXPECT_EQ(trials.number(24, trials.column("health")), 0.0);
  EXPECT_EQ(trials.number(24, trials.column("time_s")), 500.0);
}

}  // namespace

namespace {

// The real waits of a site come from the study file; by default the paper's deployment of about 15 s.
TEST(World, TheWaitsThePageGetsAreTheStudysAndByDefaultThePapers) {
  EXPECT_EQ(tava::study::preset("exp2").testbed.deploy_wait_s, 15.0);
  EXPECT_EQ(tava::study::preset("exp1").testbed.deploy_wait_s, 15.0);
  for (const double deploy : {15.0, 2.5}) {
    tava::study::Study study = short_study();
    study.testbed.deploy_wait_s = deploy;
    study.testbed.search_wait_s = 0.25;
    TempDir dir;
    Server s(dir, study);
    const Reply enrolled = s.post("/api/studies/test-study/enroll", "", {{"recruitment", Json::object()}});
    ASSERT_EQ(enrolled.status, 200) << enrolled.text;
    const Reply st = s.get("/api/state", enrolled.json["token"]);
    ASSERT_EQ(st.status, 200) << st.text;
    EXPECT_EQ(st.json["config"]["timing"]["robot_ms"], std::lround(1000 * deploy)) << st.text;
    EXPECT_EQ(st.json["config"]["timing"]["search_ms"], 250) << st.text;
  }
  tava::study::Study bad = short_study();
  bad.testbed.deploy_wait_s = -1;
  EXPECT_THROW(bad.validate(), tava::InvalidInput);
}

}  // namespace

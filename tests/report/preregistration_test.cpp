// check_plan (preregistration.hpp) on hand-made results with known p values: each verdict (the omnibus test,
// a pair in either order, a direction the data contradict, the Greenhouse–Geisser p when corrected) and each
// deviation (another study hash, another N, exclusions beyond the rules, a bad plan).
#include "tava/report/preregistration.hpp"

#include <gtest/gtest.h>

#include "tava/core/error.hpp"

namespace {

using nlohmann::json;
using tava::report::check_plan;

tava::report::Report results() {
  tava::report::Report r;
  r.results = json::array(
      {{{"study", "s"},
        {"measure", "agreements"},
        {"reported", {{"correction", "none"}, {"text", "F(2, 4) = 9.00, p = .033"}}},
        {"anova", {{"p", 0.033}}},
        {"greenhouse_geisser", {{"p", 0.2}}},
        {"pairwise",
         json::array(
             {{{"a", "non-learner"}, {"b", "adaptive-learner"}, {"mean_difference", -2.0}, {"p_bonferroni", 0.01}}})}},
       {{"study", "s"},
        {"measure", "end_trust"},
        {"reported", {{"correction", "greenhouse-geisser"}, {"text", "F(1.1, 2.2) = 5.00, p = .200"}}},
        {"anova", {{"p", 0.04}}},
        {"greenhouse_geisser", {{"p", 0.2}}},
        {"pairwise", json::array()}}});
  tava::report::StudySummary s;
  s.name = "s", s.participants = 3;
  r.studies.push_back(s);
  return r;
}

json plan(int n = 3) {
  const auto h = [](const char* id, const char* measure, const char* contrast, const char* direction) {
    return json{{"id", id}, {"measure", measure}, {"contrast", contrast}, {"direction", direction}};
  };
  return {{"study", "s"},
          {"study_sha256", "abc"},
          {"planned_participants", n},
          {"analysis", {{"alpha", 0.05}, {"exclusions", json::array({"flag_fast"})}}},
          {"hypotheses",
           json::array({h("H1", "agreements", "omnibus", "two-sided"),
                        h("H2", "agreements", "adaptive-learner vs non-learner", "greater"),
                        h("H3", "agreements", "adaptive-learner vs non-learner", "less"),
                        h("H4", "end_trust", "omnibus", "two-sided"), h("H5", "workload", "omnibus", "two-sided")})}};
}

TEST(Preregistration, VerdictsFollowTheReportedTests) {
  tava::report::PlanData data;
  data.study_sha256 = "abc", data.participants_file = true;
  const auto c = check_plan(plan(), results(), data);
  const auto& h = c.json["hypotheses"];
  ASSERT_EQ(h.size(), 5u);
  EXPECT_EQ(h[0]["verdict"], "supported");  // p = .033 < .05
  EXPECT_EQ(h[1]["verdict"], "supported");  // the pair stored the other way round: difference +2
  EXPECT_EQ(h[1]["result"], "mean difference 2, Bonferroni p = 0.010");
  EXPECT_EQ(h[2]["verdict"], "not supported (significant in the other direction)");
  EXPECT_EQ(h[3]["verdict"], "not supported");  // the GG-corrected p = .2, not the uncorrected .04
  EXPECT_EQ(h[4]["verdict"], "not tested");
  EXPECT_TRUE(c.deviations.empty());
  EXPECT_NE(c.markdown.find("No deviations from the plan."), std::string::npos);
}

TEST(Preregistration, DeviationsAreFlagged) {
  tava::report::PlanData data;
  data.study_sha256 = "def", data.participants_file = true;
  data.excluded_beyond_rules = {"p00002"};
  data.flagged_not_excluded = {"p00003"};
  const auto c = check_plan(plan(4), results(), data);
  ASSERT_EQ(c.deviations.size(), 4u);
  EXPECT_EQ(c.deviations[0], "another study definition: the data's SHA-256 is def, the plan's abc");
  EXPECT_EQ(c.deviations[1], "another N: 3 participants analysed, 4 planned");
  EXPECT_EQ(c.deviations[2], "participant p00002 excluded without a flag of the plan's exclusion rules");
  EXPECT_EQ(c.deviations[3], "participant p00003 has a flag of the plan's exclusion rules but is not excluded");
  EXPECT_EQ(check_plan(plan(), results(), {}).deviations.size(), 2u);  // no study.toml, no participants.csv
}

TEST(Preregistration, APlanWithoutItsKeysIsRefusedByName) {
  json bad = plan();
  bad.erase("study_sha256");
  try {
    check_plan(bad, results(), {});
    FAIL();
  } catch (const tava::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("study_sha256"), std::string::npos);
  }
}

TEST(Preregistration, AContrastThatIsNeitherOmnibusNorAPairIsRefusedByName) {
  json bad = plan();
  bad["hypotheses"][1]["contrast"] = "aligned";  // no " vs "
  try {
    check_plan(bad, results(), {});
    FAIL();
  } catch (const tava::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("hypothesis H2: contrast 'aligned'"), std::string::npos) << e.what();
  }
}

}  // namespace

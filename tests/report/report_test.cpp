// libs/report: build_report on fixed data sets gives the bytes `tava report` wrote before the report moved out
// of the command (golden/, written by that binary: `tava report --data report` on tests/stats/data/report, and
// `--data exp2-missions` on data/exp2-missions, missions.csv of `tava simulate --study exp2 --participants 24
// --seed 1`), in memory; errors are bad input naming the file; the server's CSV texts give the same report.
#include "tava/report/report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tava/core/error.hpp"

namespace {

namespace fs = std::filesystem;
using tava::InvalidInput;
namespace report = tava::report;

fs::path test_dir() {
  const char* dir = std::getenv("TAVA_REPORT_TESTS");
  return dir ? fs::path(dir) : fs::path("tests/report");
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) ADD_FAILURE() << p << ": cannot be read";
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::optional<std::string> read_if(const fs::path& p) {
  if (!fs::exists(p)) return std::nullopt;
  return read(p);
}

// The tables of a data folder as the server gives them: CSV texts.
report::Tables tables_of(const fs::path& dir, const std::string& source) {
  const auto trials = read_if(dir / "trials.csv"), questionnaires = read_if(dir / "questionnaires.csv");
  auto t = report::tables_from_csv(read(dir / "missions.csv"),
                                   trials ? std::optional<std::string_view>(*trials) : std::nullopt,
                                   questionnaires ? std::optional<std::string_view>(*questionnaires) : std::nullopt);
  t.source = source;
  return t;
}

std::vector<std::string> paths(const report::Report& r) {
  std::vector<std::string> out;
  for (const auto& f : r.files) out.push_back(f.path);
  return out;
}

void expect_golden(const report::Report& r, const std::string& name) {
  for (const char* file : {"table1.md", "table1.tex", "table1.csv", "report.md", "results.json", "report.html"}) {
    const std::string golden = read(test_dir() / "golden" / name / file);
    EXPECT_EQ(r.file(file), golden) << name << "/" << file << " differs from the report of before";
  }
  for (const auto& f : r.files) {
    if (f.path.rfind("figures/", 0) != 0) continue;
    EXPECT_EQ(f.content.rfind("<svg ", 0), 0u) << f.path;
    EXPECT_NE(r.html().find(f.content), std::string::npos) << f.path << " is not embedded in report.html";
  }
}

TEST(BuildReport, TwoStudiesGiveTheBytesOfBefore) {
  const auto r = report::build_report(tables_of(test_dir() / ".." / "stats" / "data" / "report", "report"));
  EXPECT_EQ(paths(r),
            (std::vector<std::string>{
                "table1.md", "table1.tex", "table1.csv", "report.md", "results.json", "report.html",
                "figures/exp-sim_average_trust.svg", "figures/exp-sim_end_trust.svg", "figures/exp-sim_agreements.svg",
                "figures/exp-sim_performance.svg", "figures/exp-sim_trust_over_sites.svg",
                "figures/exp__human___pilot_average_trust.svg", "figures/exp__human___pilot_end_trust.svg",
                "figures/exp__human___pilot_muir_trust.svg", "figures/exp__human___pilot_agreements.svg",
                "figures/exp__human___pilot_reliance_intentions.svg", "figures/exp__human___pilot_workload.svg",
                "figures/exp__human___pilot_performance.svg", "figures/exp__human___pilot_trust_over_sites.svg"}));
  expect_golden(r, "report");
  ASSERT_EQ(r.studies.size(), 2u);
  EXPECT_EQ(r.studies[0].name, "exp-sim");
  EXPECT_EQ(r.studies[0].participants, 8u);
  ASSERT_FALSE(r.studies[0].measures.empty());
  EXPECT_EQ(r.studies[0].measures[0].label, "Average trust");
  EXPECT_EQ(r.studies[0].measures[0].text.rfind("F(2, 14) = 29.51, p < .001", 0), 0u) << r.studies[0].measures[0].text;
  EXPECT_EQ(r.notes.front(), "2 studies in missions.csv, reported separately.");
  EXPECT_EQ(r.results.size(), 11u) << "4 simulated measures + 7 human ones";
}

TEST(BuildReport, GreenhouseGeisserCorrectionsAndNoTrialsGiveTheBytesOfBefore) {
  const auto r = report::build_report(tables_of(test_dir() / "data" / "exp2-missions", "exp2-missions"));
  expect_golden(r, "exp2-missions");
  EXPECT_EQ(r.notes, (std::vector<std::string>{"No trials.csv: no trust-over-sites chart."}));
  ASSERT_EQ(r.studies.size(), 1u);
  int corrected = 0;
  for (const auto& m : r.studies[0].measures)
    corrected += m.text.find("Greenhouse-Geisser corrected") != std::string::npos;
  EXPECT_EQ(corrected, 3) << "end trust, agreements and performance fail Mauchly's test";
  for (const auto& j : r.results) {
    const bool gg = j["reported"]["correction"] == "greenhouse-geisser";
    EXPECT_EQ(gg, j["mauchly"]["p"].get<double>() < 0.05) << j["measure"];
    EXPECT_EQ(j["reported"]["df1"], gg ? j["greenhouse_geisser"]["df1"] : j["anova"]["df1"]) << j["measure"];
  }
}

TEST(BuildReport, TheSourceIsShownEscapedAndNothingElseDependsOnIt) {
  auto t = tables_of(test_dir() / "data" / "exp2-missions", "a <b> & c");
  const std::string html = report::report_html(t);
  EXPECT_NE(html.find("Data: <code>a &lt;b&gt; &amp; c</code>"), std::string::npos);
  t.source = "exp2-missions";
  EXPECT_EQ(report::report_html(t), read(test_dir() / "golden" / "exp2-missions" / "report.html"));
}

TEST(BuildReport, ErrorsAreBadInputNamingTheFile) {
  const auto message = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const InvalidInput& e) {
      EXPECT_EQ(e.exit_code(), 2);
      return e.what();
    }
    ADD_FAILURE() << "no InvalidInput";
    return "";
  };
  EXPECT_NE(message([] { (void)report::tables_from_csv("a,b\n1,2\n", "x,\"y\n", std::nullopt); }).find("trials.csv"),
            std::string::npos);
  const std::string no_strategy = message([] {
    (void)report::build_report(
        report::tables_from_csv("participant,average_trust\np1,0.5\n", std::nullopt, std::nullopt));
  });
  EXPECT_NE(no_strategy.find("missions.csv: no column 'strategy'"), std::string::npos) << no_strategy;
  const std::string empty = message([] {
    (void)report::build_report(
        report::tables_from_csv("participant,strategy,average_trust\n", std::nullopt, std::nullopt));
  });
  EXPECT_NE(empty.find("missions.csv: no finished missions yet"), std::string::npos) << empty;
  const std::string questionnaire = message([] {
    (void)report::build_report(report::tables_from_csv("participant,strategy\n", std::nullopt, "item,response\n"));
  });
  EXPECT_NE(questionnaire.find("questionnaires.csv: no column 'instrument'"), std::string::npos) << questionnaire;
}

// A pilot of one participant (or data of one strategy): descriptives per strategy, no ANOVA, and a note of
// what the tests need; a second complete participant brings the ANOVA.
TEST(Report, OneParticipantGivesDescriptivesAndSaysWhatTheTestsNeed) {
  const std::string one_csv =
      "participant,strategy,average_trust,agreements\n"
      "p1,adaptive-learner,0.6,30\np1,non-learner,0.5,20\np1,non-adaptive-learner,0.25,\n";
  const report::Report r = report::build_report(report::tables_from_csv(one_csv, std::nullopt, std::nullopt));
  ASSERT_EQ(r.results.size(), 2u);
  const auto& trust = r.results[0];
  EXPECT_EQ(trust["measure"], "average_trust");
  EXPECT_TRUE(trust["reported"].is_null());
  ASSERT_EQ(trust["conditions"].size(), 3u);
  EXPECT_EQ(trust["conditions"][0]["name"], "non-learner");  // Table 1's order, not the file's
  EXPECT_EQ(trust["conditions"][0]["mean"], 0.5);
  EXPECT_EQ(trust["conditions"][0]["n"], 1);
  EXPECT_TRUE(trust["conditions"][0]["sd"].is_null());
  EXPECT_EQ(trust["conditions"][2]["name"], "adaptive-learner");
  EXPECT_EQ(trust["conditions"][2]["mean"], 0.6);
  EXPECT_NE(trust["note"].get<std::string>().find(
                "needs at least 2 participants with a value for every strategy; the data have 1"),
            std::string::npos)
      << trust.dump();
  // agreements has no value for one strategy: two strategies' descriptives
  EXPECT_EQ(r.results[1]["conditions"].size(), 2u);
  const std::string& table = r.file("table1.md");
  EXPECT_NE(table.find("0.50 (n = 1)"), std::string::npos) << table;
  EXPECT_NE(table.find("0.25 (n = 1)"), std::string::npos) << table;
  EXPECT_EQ(table.find("F("), std::string::npos) << table;
  EXPECT_NE(r.file("report.md").find("descriptives only: a repeated-measures ANOVA needs at least 2"),
            std::string::npos);
  EXPECT_EQ(r.file("table1.csv").find("nan"), std::string::npos) << r.file("table1.csv");
  EXPECT_NE(r.html().find("descriptives only"), std::string::npos);

  // One strategy only: the reason is the number of strategies.
  const report::Report single = report::build_report(report::tables_from_csv(
      "participant,strategy,average_trust\np1,non-learner,0.5\np2,non-learner,0.7\n", std::nullopt, std::nullopt));
  EXPECT_NEAR(single.results[0]["conditions"][0]["mean"].get<double>(), 0.6, 1e-15);
  EXPECT_NEAR(single.results[0]["conditions"][0]["sd"].get<double>(), std::sqrt(0.02), 1e-15);
  EXPECT_NE(single.results[0]["note"].get<std::string>().find("needs at least 2 strategies; the data have 1"),
            std::string::npos);

  // Two complete participants: the ANOVA (F is defined), no note.
  const report::Report two = report::build_report(
      report::tables_from_csv("participant,strategy,average_trust\np1,non-learner,0.5\np1,adaptive-learner,0.6\n"
                              "p2,non-learner,0.4\np2,adaptive-learner,0.8\n",
                              std::nullopt, std::nullopt));
  EXPECT_FALSE(two.results[0]["reported"].is_null());
  EXPECT_FALSE(two.results[0].contains("note"));
}

TEST(AnovaJson, UndefinedIsNullInfinityAString) {
  EXPECT_TRUE(report::value_json(std::nullopt).is_null());
  EXPECT_EQ(report::value_json(HUGE_VAL), "inf");
  EXPECT_EQ(report::value_json(-HUGE_VAL), "-inf");
  EXPECT_EQ(report::value_json(0.25), 0.25);
}

}  // namespace

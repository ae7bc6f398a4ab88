// libs/report: build_report on fixed data sets gives the bytes `tava report` wrote before the report moved out
// of the command (golden/, written by that binary: `tava report --data report` on tests/stats/data/report, and
// `--data exp2-missions` on data/exp2-missions, missions.csv of `tava simulate --study exp2 --participants 24
// --seed 1`; since issue 13 with the Objectives section added: objectives.* and its part of report.md and
// report.html, nothing else changed), in memory; errors are bad input naming the file; the server's CSV texts give the
// same report. The participants table and the per-mission questionnaire scores on hand-made data (data/questionnaires),
// by hand.
#include "tava/report/report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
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
  for (const char* file : {"table1.md", "table1.tex", "table1.csv", "report.md", "results.json", "report.html",
                           "objectives.md", "objectives.tex", "objectives.csv", "objectives.json"}) {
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
  EXPECT_EQ(paths(r), (std::vector<std::string>{"table1.md",
                                                "table1.tex",
                                                "table1.csv",
                                                "report.md",
                                                "results.json",
                                                "report.html",
                                                "objectives.md",
                                                "objectives.tex",
                                                "objectives.csv",
                                                "objectives.json",
                                                "figures/exp-sim_average_trust.svg",
                                                "figures/exp-sim_end_trust.svg",
                                                "figures/exp-sim_agreements.svg",
                                                "figures/exp-sim_performance.svg",
                                                "figures/exp-sim_trust_over_sites.svg",
                                                "figures/exp__human___pilot_average_trust.svg",
                                                "figures/exp__human___pilot_end_trust.svg",
                                                "figures/exp__human___pilot_muir_trust.svg",
                                                "figures/exp__human___pilot_agreements.svg",
                                                "figures/exp__human___pilot_reliance_intentions.svg",
                                                "figures/exp__human___pilot_workload.svg",
                                                "figures/exp__human___pilot_performance.svg",
                                                "figures/exp__human___pilot_trust_over_sites.svg"}));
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

// The hand-made study of tests/report/data/questionnaires: 5 participants with missions (p5 without a row in
// participants.csv), p9 in participants.csv without a mission; per-mission NASA-TLX scores after true_kappa.
report::Report questionnaires_report() {
  auto t = tables_of(test_dir() / "data" / "questionnaires", "questionnaires");
  t.participants =
      tava::stats::parse_csv(read(test_dir() / "data" / "questionnaires" / "participants.csv"), "participants.csv");
  return report::build_report(t);
}

// The lines of a text, without their line ends (LF or CRLF).
std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();  // to_csv ends records with CRLF
    out.push_back(line);
  }
  return out;
}

// By hand: ages 20, 22, 25, 29 (p9's 80 does not count): mean 24, SD √(46 / 3) = 3.9157800; extraversion
// 3.5, 4, 2.25, 1: mean 2.6875, SD √(5.421875 / 3) = 1.3443555; gender and department counted, most frequent
// first, ties by value; the empty department answer is not counted.
TEST(ParticipantsTable, CountsTheParticipantsWithAMissionByHand) {
  const auto r = questionnaires_report();
  EXPECT_EQ(lines(r.file("participants.csv")),
            (std::vector<std::string>{
                "study,column,label,kind,n,mean,sd,min,max,value,count",
                "exp2,,N,participants,5,,,,,,",
                "exp2,demographics_age,Age,numeric,4,24,3.915780041,20,29,,",
                "exp2,demographics_gender,Gender,categorical,4,,,,,Female,2",
                "exp2,demographics_gender,Gender,categorical,4,,,,,Male,1",
                "exp2,demographics_gender,Gender,categorical,4,,,,,Non-binary,1",
                "exp2,demographics_department,demographics_department,categorical,3,,,,,CS,2",
                "exp2,demographics_department,demographics_department,categorical,3,,,,,ME,1",
                "exp2,ipip_extraversion,ipip_extraversion,numeric,4,2.6875,1.344355484,1,4,,",
            }));
  const std::string& md = r.file("participants.md");
  for (const char* cell :
       {"Participants. exp2: N = 5", "24.00 ± 3.92 (range 20–29)", "Female 2, Male 1, Non-binary 1", "CS 2, ME 1",
        "2.69 ± 1.34 (range 1–4)", "1 participant(s) with a mission have no row in participants.csv.",
        "the exports leave out pilot and excluded participants"})
    EXPECT_NE(md.find(cell), std::string::npos) << cell << " not in\n" << md;
  EXPECT_LT(md.find("| Age"), md.find("| Gender"));
  EXPECT_LT(md.find("| Gender"), md.find("| demographics_department"));
  EXPECT_NE(r.file("participants.tex").find("24.00 $\\pm$ 3.92"), std::string::npos) << r.file("participants.tex");
  ASSERT_EQ(r.studies.size(), 1u);
  const std::string sentence = "N = 5; age 24.00 ± 3.92 (range 20–29); gender: Female 2, Male 1, Non-binary 1";
  EXPECT_EQ(r.studies[0].participants_text, sentence);
  EXPECT_NE(r.file("report.md").find("- **Participants**: " + sentence), std::string::npos);
  EXPECT_NE(r.html().find("<b>Participants</b>: " + sentence), std::string::npos);
  EXPECT_NE(r.html().find("Participants. exp2: N = 5"), std::string::npos);
  EXPECT_EQ(paths(r)[3], "participants.md");
  EXPECT_EQ(paths(r)[5], "participants.csv");
}

// n participants each with a mission of every strategy and participants.csv answering `nationality` (one per
// participant; empty: not answered).
report::Tables nationality_tables(const std::vector<std::string>& nationality) {
  std::string missions = "participant,strategy,average_trust\n",
              participants = "participant,viewport_height,demographics_nationality,flag_fast\n";
  for (std::size_t i = 0; i < nationality.size(); ++i) {
    std::string id = "p";
    id += std::to_string(i);
    for (const char* s : {"non-learner", "adaptive-learner"})
      missions += id + "," + s + ",0." + std::to_string(i % 7 + 1) + "\n";
    participants += id + ",900," + nationality[i] + ",0\n";
  }
  return report::tables_from_csv(missions, std::nullopt, std::nullopt, participants);
}

std::string nationality_cell(const std::vector<std::string>& nationality) {
  const auto r = report::build_report(nationality_tables(nationality));
  const std::string md = r.file("participants.md");
  const auto at = md.find("| demographics_nationality");
  EXPECT_NE(at, std::string::npos) << md;
  return at == std::string::npos ? "" : md.substr(at, md.find('\n', at) - at);
}

std::vector<std::string> distinct(std::size_t n, std::size_t each = 1) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n; ++i) {
    std::string value = "N";
    value += std::to_string(i + 10);
    out.insert(out.end(), each, value);
  }
  return out;
}

// Free text: more than half of the answers distinct and more than 10 distinct values: not listed.
TEST(ParticipantsTable, FreeTextIsCountedNotListed) {
  EXPECT_NE(nationality_cell(distinct(11)).find("11 answers, free text"), std::string::npos);
  auto twenty_one = distinct(11, 2);
  twenty_one.pop_back();  // 21 answers, 11 distinct
  EXPECT_NE(nationality_cell(twenty_one).find("21 answers, free text"), std::string::npos);
  // 22 answers, 11 distinct (not more than half): counted
  EXPECT_NE(nationality_cell(distinct(11, 2)).find("N10 2, N11 2"), std::string::npos);
  // 10 distinct of 10 (not more than 10): counted
  EXPECT_NE(nationality_cell(distinct(10)).find("N10 1, N11 1"), std::string::npos);
  auto unanswered = distinct(11);
  unanswered.insert(unanswered.end(), 3, "");
  const std::string cell = nationality_cell(unanswered);
  EXPECT_NE(cell.find("| 11 "), std::string::npos) << cell;
  EXPECT_NE(cell.find("11 answers, free text"), std::string::npos) << cell;
}

TEST(ParticipantsTable, ErrorsNameTheRow) {
  const std::string missions = "participant,strategy,average_trust\np1,non-learner,0.5\n";
  try {
    (void)report::build_report(report::tables_from_csv(missions, std::nullopt, std::nullopt, "id,age\np1,20\n"));
    ADD_FAILURE() << "no InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("participants.csv: no column 'participant'"), std::string::npos) << e.what();
  }
  try {
    (void)report::build_report(
        report::tables_from_csv(missions, std::nullopt, std::nullopt, "participant,demographics_age\np1,20\np1,21\n"));
    ADD_FAILURE() << "no InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(
        std::string(e.what()).find("participants.csv row 3, column 'participant': participant 'p1' appears twice"),
        std::string::npos)
        << e.what();
  }
}

// Ids repeat across studies: participants.csv's rows are matched by study and participant; one CSV for all.
TEST(ParticipantsTable, IsOnePerStudy) {
  const std::string missions =
      "study,participant,strategy,average_trust\n"
      "a,p1,non-learner,0.5\na,p1,adaptive-learner,0.6\na,p2,non-learner,0.4\na,p2,adaptive-learner,0.8\n"
      "b,p1,non-learner,0.3\nb,p1,adaptive-learner,0.7\n";
  const std::string participants =
      "study,participant,viewport_height,demographics_age,flag_fast\n"
      "a,p1,900,20,0\na,p2,900,30,0\nb,p1,900,41,0\nb,p2,900,99,0\n";
  const auto r = report::build_report(report::tables_from_csv(missions, std::nullopt, std::nullopt, participants));
  ASSERT_EQ(r.studies.size(), 2u);
  EXPECT_EQ(r.studies[0].participants_text, "N = 2; age 25.00 ± 7.07 (range 20–30)");
  EXPECT_EQ(r.studies[1].participants_text, "N = 1; age 41.00 (range 41–41, n = 1)");
  EXPECT_EQ(
      lines(r.file("participants.csv")),
      (std::vector<std::string>{"study,column,label,kind,n,mean,sd,min,max,value,count", "a,,N,participants,2,,,,,,",
                                "a,demographics_age,Age,numeric,2,25,7.071067812,20,30,,", "b,,N,participants,1,,,,,,",
                                "b,demographics_age,Age,numeric,1,41,,41,41,,"}));
}

// Today's export (no viewport or questionnaire columns): N only.
TEST(ParticipantsTable, AnExportWithoutQuestionnaireColumnsGivesN) {
  const auto r = report::build_report(report::tables_from_csv(
      "participant,strategy,average_trust\np1,non-learner,0.5\n", std::nullopt, std::nullopt,
      "study,participant,source,recruitment_platform,pilot,excluded,started_at,completed_at,flag_fast\n"
      "s,p1,human,prolific,0,0,2026-03-01T10:00:00Z,,1\n"));
  EXPECT_EQ(r.studies[0].participants_text, "N = 1");
  EXPECT_EQ(lines(r.file("participants.csv")).size(), 2u) << r.file("participants.csv");
}

// missions.csv's columns after true_kappa: each analysed like Table 1's measures; an empty one skipped.
TEST(QuestionnaireMeasures, AreRowsOfTable1WithTheirOwnAnova) {
  const auto r = questionnaires_report();
  std::vector<std::string> measures;
  for (const auto& j : r.results) measures.push_back(j["measure"]);
  EXPECT_EQ(measures, (std::vector<std::string>{"average_trust", "end_trust", "agreements", "performance", "tlx_mental",
                                                "tlx_effort", "tlx_frustration"}));
  const std::string& md = r.file("table1.md");
  EXPECT_NE(md.find("NASA-TLX: effort"), std::string::npos) << md;
  EXPECT_NE(md.find("NASA-TLX: frustration"), std::string::npos) << md;
  EXPECT_EQ(md.find("NASA-TLX: physical demand |"), std::string::npos) << md;
  EXPECT_NE(md.find("NASA-TLX: physical demand: skipped, column 'tlx_physical' is empty for every participant"),
            std::string::npos)
      << md;
  EXPECT_NE(r.file("table1.csv").find("\nexp2,tlx_effort,"), std::string::npos);
  EXPECT_NE(r.file("report.md").find("- **NASA-TLX: effort**: F(2, 8) = "), std::string::npos) << r.file("report.md");
  EXPECT_NO_THROW((void)r.file("figures/exp2_tlx_effort.svg"));
  EXPECT_THROW((void)r.file("figures/exp2_tlx_physical.svg"), std::out_of_range);
  // effort means by hand: non-learner (60+70+50+80+65)/5 = 65, adaptive-learner (40+45+35+50+40)/5 = 42
  EXPECT_EQ(r.results[5]["conditions"][0]["mean"], 65.0);
  EXPECT_EQ(r.results[5]["conditions"][2]["mean"], 42.0);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string f; std::getline(in, f, ',');) fields.push_back(f);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// A CSV without quoted fields with every line's fields changed by edit(fields, is the header).
std::string edit_csv(const std::string& csv, const std::function<void(std::vector<std::string>&, bool)>& edit) {
  std::string out;
  bool header = true;
  for (const auto& line : lines(csv)) {
    auto fields = split(line);
    edit(fields, header);
    header = false;
    for (std::size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
    out += "\n";
  }
  return out;
}

// Property: a questionnaire column's analysis is the one of the same values in muir_trust (the simulated
// exp2 data, where three measures need the Greenhouse-Geisser correction).
TEST(QuestionnaireMeasures, AnalysedAsTheSameValuesInMuirTrust) {
  const std::string base = read(test_dir() / "data" / "exp2-missions" / "missions.csv");
  const auto header = split(lines(base)[0]);
  const auto index = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t muir = index("muir_trust"), agreements = index("agreements");
  ASSERT_LT(muir, header.size());
  ASSERT_LT(agreements, header.size());
  const auto score = [&](const std::vector<std::string>& f) { return std::to_string(std::stod(f[agreements]) * 2.5); };
  const std::string extra =
      edit_csv(base, [&](std::vector<std::string>& f, bool h) { f.push_back(h ? "tlx_effort" : score(f)); });
  const std::string in_muir = edit_csv(base, [&](std::vector<std::string>& f, bool h) {
    if (!h) f[muir] = score(f);
  });
  const auto a = report::build_report(report::tables_from_csv(extra, std::nullopt, std::nullopt));
  const auto b = report::build_report(report::tables_from_csv(in_muir, std::nullopt, std::nullopt));
  nlohmann::json ja, jb;
  for (const auto& j : a.results) {
    if (j["measure"] == "tlx_effort") ja = j;
  }
  for (const auto& j : b.results) {
    if (j["measure"] == "muir_trust") jb = j;
  }
  ASSERT_FALSE(ja.is_null());
  ASSERT_FALSE(jb.is_null());
  ja.erase("measure");
  jb.erase("measure");
  EXPECT_EQ(ja, jb);
  EXPECT_EQ(a.results.size(), b.results.size());
  const auto row = [](const std::string& csv, const std::string& measure) {
    for (const auto& l : lines(csv)) {
      if (l.find("," + measure + ",") != std::string::npos) return l.substr(l.find(measure) + measure.size());
    }
    return std::string("none");
  };
  EXPECT_EQ(row(a.file("table1.csv"), "tlx_effort"), row(b.file("table1.csv"), "muir_trust"));
}

TEST(AnovaJson, UndefinedIsNullInfinityAString) {
  EXPECT_TRUE(report::value_json(std::nullopt).is_null());
  EXPECT_EQ(report::value_json(HUGE_VAL), "inf");
  EXPECT_EQ(report::value_json(-HUGE_VAL), "-inf");
  EXPECT_EQ(report::value_json(0.25), 0.25);
}

// The hand-made three-objective study of data/three-objectives (health, time, battery; 4 participants × 3
// strategies; end_<id> the amount left, estimated and true weights per objective).
report::Tables three_objectives(bool with_task) {
  auto t = tables_of(test_dir() / "data" / "three-objectives", "three-objectives");
  if (with_task) t.objectives = {{"health", "Health", "points"}, {"time", "Time", "s"}, {"battery", "Battery", "%"}};
  return t;
}

const nlohmann::json& objective(const report::Report& r, const std::string& measure) {
  for (const auto& j : r.objectives) {
    if (j["measure"] == measure) return j;
  }
  static const nlohmann::json none;
  ADD_FAILURE() << "no objective measure " << measure;
  return none;
}

// Every per-objective measure's descriptives by hand (mean; SD² as a fraction): end_health 50 (350/3), 60
// (50/3), 87.5 (125/3); end_time 690 (2600/3), 670 (2000/3), 510 (2000/3); end_battery 91 (20/3), 86 (6), 73
// (20/3); the estimated weights and their absolute errors against the true weights from the file's 0.05 steps.
TEST(Objectives, DescriptivesOfEveryObjectiveMeasureByHand) {
  const auto r = report::build_report(three_objectives(true));
  std::vector<std::string> measures;
  for (const auto& j : r.objectives) measures.push_back(j["measure"]);
  EXPECT_EQ(measures, (std::vector<std::string>{"end_health", "end_time", "end_battery", "estimated_health_weight",
                                                "estimated_health_weight_abs_error", "estimated_time_weight",
                                                "estimated_time_weight_abs_error", "estimated_battery_weight",
                                                "estimated_battery_weight_abs_error"}));
  struct Expected {
    const char* measure;
    double mean[3], variance[3];  // non-learner, non-adaptive-learner, adaptive-learner
  };
  const Expected expected[] = {
      {"end_health", {50, 60, 87.5}, {350.0 / 3, 50.0 / 3, 125.0 / 3}},
      {"end_time", {690, 670, 510}, {2600.0 / 3, 2000.0 / 3, 2000.0 / 3}},
      {"end_battery", {91, 86, 73}, {20.0 / 3, 6, 20.0 / 3}},
      // 0.34 each; (.5 .45 .6 .45); (.55 .5 .65 .4)
      {"estimated_health_weight", {0.34, 0.5, 0.525}, {0, 1.0 / 200, 13.0 / 1200}},
      // |est − true|: (.26 .16 .36 .06); (.1 .05 .1 .05); (.05 0 .05 0)
      {"estimated_health_weight_abs_error", {0.21, 0.075, 0.025}, {1.0 / 60, 1.0 / 1200, 1.0 / 1200}},
      {"estimated_time_weight", {0.33, 0.2875, 0.25}, {0, 19.0 / 4800, 1.0 / 150}},
      // (.13 .03 .23 .07); (.1 .05 .1 .1); (.05 .05 .05 .05)
      {"estimated_time_weight_abs_error", {0.115, 0.0875, 0.05}, {227.0 / 30000, 1.0 / 1600, 0}},
      {"estimated_battery_weight", {0.33, 0.2125, 0.225}, {0, 1.0 / 1600, 1.0 / 1200}},
      // (.13 .13 .13 .13); (0 0 0 .05); (0 .05 0 .05)
      {"estimated_battery_weight_abs_error", {0.13, 0.0125, 0.025}, {0, 1.0 / 1600, 1.0 / 1200}},
  };
  const char* strategies[] = {"non-learner", "non-adaptive-learner", "adaptive-learner"};
  for (const auto& e : expected) {
    const auto& j = objective(r, e.measure);
    ASSERT_EQ(j["conditions"].size(), 3u) << e.measure;
    for (int s = 0; s < 3; ++s) {
      const auto& c = j["conditions"][s];
      EXPECT_EQ(c["name"], strategies[s]) << e.measure;
      EXPECT_EQ(c["n"], 4) << e.measure;
      EXPECT_NEAR(c["mean"].get<double>(), e.mean[s], 1e-12) << e.measure << " " << strategies[s];
      EXPECT_NEAR(c["sd"].get<double>(), std::sqrt(e.variance[s]), 1e-9) << e.measure << " " << strategies[s];
    }
  }
  EXPECT_EQ(objective(r, "end_battery")["objective"], "battery");
  EXPECT_EQ(objective(r, "end_battery")["kind"], "outcome");
  EXPECT_EQ(objective(r, "estimated_time_weight")["kind"], "estimated_weight");
  EXPECT_TRUE(objective(r, "estimated_time_weight")["reported"].is_null());
  EXPECT_EQ(objective(r, "estimated_time_weight_abs_error")["kind"], "weight_error");
}

// end_health's ANOVA by hand (rm_anova.hpp's formulas): grand mean 395/6, SS_effect = 4 Σ (m_j − m)² = 9050/3,
// SS_subjects = 725/3, SS_error = 850/3, F = (9050/3 / 2) / (850/3 / 6) = 543/17, and for df1 = 2 the F tail is
// (1 + 2F/df2)^(−df2/2) = (17/198)³; ηp² = 9050 / (9050 + 850) = 181/198. Sphericity: S = the covariance of the
// orthonormal contrasts (1, −1, 0)/√2, (1, 1, −2)/√6, W = det S / (tr S / 2)² = 0.9342561, χ² = −2 ln W and for
// df 2 its tail e^(−χ²/2) = W: not rejected, so the uncorrected test is reported; ε_GG = tr² S / (2 tr S²).
// Pairwise non-learner vs adaptive-learner: d = (−35, −50, −30, −35), t(3) = −37.5 / (√75 / 2) = −5√3, its
// two-sided p = 1 − (2/π)(atan(x) + x / (1 + x²)) with x = |t| / √3 = 5, Bonferroni × 3.
TEST(Objectives, TheAnovaOfEndHealthByHand) {
  const auto r = report::build_report(three_objectives(true));
  const auto& j = objective(r, "end_health");
  EXPECT_EQ(j["study"], "drone-battery");
  EXPECT_NEAR(j["anova"]["ss_effect"].get<double>(), 9050.0 / 3, 1e-9);
  EXPECT_NEAR(j["anova"]["ss_subjects"].get<double>(), 725.0 / 3, 1e-9);
  EXPECT_NEAR(j["anova"]["ss_error"].get<double>(), 850.0 / 3, 1e-9);
  EXPECT_EQ(j["anova"]["df1"], 2.0);
  EXPECT_EQ(j["anova"]["df2"], 6.0);
  EXPECT_NEAR(j["anova"]["F"].get<double>(), 543.0 / 17, 1e-9);
  EXPECT_NEAR(j["anova"]["p"].get<double>(), std::pow(17.0 / 198, 3), 1e-12);
  EXPECT_NEAR(j["anova"]["partial_eta_squared"].get<double>(), 181.0 / 198, 1e-12);
  EXPECT_NEAR(j["mauchly"]["w"].get<double>(), 0.9342560553633218, 1e-9);
  EXPECT_NEAR(j["mauchly"]["p"].get<double>(), 0.9342560553633218, 1e-9);
  EXPECT_NEAR(j["greenhouse_geisser"]["epsilon"].get<double>(), 0.9383116883116884, 1e-9);
  EXPECT_EQ(j["reported"]["correction"], "none");
  ASSERT_EQ(j["pairwise"].size(), 3u);
  const auto& nl_al = j["pairwise"][1];
  EXPECT_EQ(nl_al["a"], "non-learner");
  EXPECT_EQ(nl_al["b"], "adaptive-learner");
  EXPECT_NEAR(nl_al["t"].get<double>(), -5 * std::sqrt(3.0), 1e-9);
  const double pi = std::acos(-1.0);
  EXPECT_NEAR(nl_al["p_bonferroni"].get<double>(), 3 * (1 - 2 / pi * (std::atan(5.0) + 5.0 / 26)), 1e-9);
  EXPECT_EQ(r.studies[0].objectives[0].label, "End health (points)");
  // The pair's 95% interval by hand: m ± t(.975, 3) · se with t(.975, 3) = 3.182446305284263 (R's qt).
  const double m = nl_al["mean_difference"].get<double>(), se = m / nl_al["t"].get<double>();
  EXPECT_NEAR(nl_al["mean_difference_ci"]["lower"].get<double>(), m - 3.182446305284263 * se, 1e-9);
  EXPECT_NEAR(nl_al["mean_difference_ci"]["upper"].get<double>(), m + 3.182446305284263 * se, 1e-9);
  EXPECT_EQ(nl_al["mean_difference_ci"]["level"].get<double>(), 0.95);
  EXPECT_EQ(j["reported"]["partial_eta_squared_ci"]["level"].get<double>(), 0.9);
  EXPECT_EQ(r.studies[0].objectives[0].text, "F(2, 6) = 31.94, p < .001, ηp² = .91, 90% CI [.69, .96]");
  EXPECT_NO_THROW((void)r.file("figures/drone-battery_end_health.svg"));
  EXPECT_THROW((void)r.file("figures/drone-battery_estimated_health_weight.svg"), std::out_of_range);
}

// The section's rows carry the task's labels and units; Table 1 stays the paper's (no objective row); without
// the task the ids name them and the numbers are the same.
TEST(Objectives, AreASectionOfTheirOwnLabelledByTheTask) {
  const auto r = report::build_report(three_objectives(true));
  std::vector<std::string> labels;
  for (const auto& m : r.studies[0].objectives) labels.push_back(m.label);
  EXPECT_EQ(labels, (std::vector<std::string>{"End health (points)", "End time (s)", "End battery (%)",
                                              "Estimated health weight", "Estimated health weight, absolute error",
                                              "Estimated time weight", "Estimated time weight, absolute error",
                                              "Estimated battery weight", "Estimated battery weight, absolute error"}));
  EXPECT_EQ(r.studies[0].objectives[3].text,
            "non-learner 0.34 ± 0.00, non-adaptive-learner 0.50 ± 0.07, "
            "adaptive-learner 0.53 ± 0.10");
  const std::string& md = r.file("objectives.md");
  EXPECT_NE(md.find("Objectives. drone-battery: mean ± SD per objective measure and strategy (n = 4)"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| End battery (%)*** | 91.00 ± 2.58 | 86.00 ± 2.45 | 73.00 ± 2.58 |"), std::string::npos) << md;
  EXPECT_EQ(r.file("table1.md").find("End health"), std::string::npos);
  EXPECT_NE(r.file("report.md").find("### Objectives"), std::string::npos);
  EXPECT_NE(r.html().find("<h3>Objectives</h3>"), std::string::npos);
  EXPECT_NE(r.file("objectives.csv").find("\ndrone-battery,end_time,690,"), std::string::npos)
      << r.file("objectives.csv");
  const auto by_id = report::build_report(three_objectives(false));
  EXPECT_EQ(by_id.studies[0].objectives[0].label, "End health");
  EXPECT_EQ(by_id.studies[0].objectives[2].label, "End battery");
  EXPECT_EQ(by_id.objectives, r.objectives);
}

// A folder of an older tava (no end_battery, no true weights): the rest is reported, what is absent named.
TEST(Objectives, AbsentColumnsAreSkippedWithANote) {
  const std::string base = read(test_dir() / "data" / "three-objectives" / "missions.csv");
  const auto header = split(lines(base)[0]);
  std::vector<bool> keep;
  for (const auto& name : header) keep.push_back(name != "end_battery" && name.rfind("true_", 0) != 0);
  const std::string older = edit_csv(base, [&](std::vector<std::string>& f, bool) {
    std::vector<std::string> kept;
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (keep[i]) kept.push_back(f[i]);
    }
    f = kept;
  });
  auto t = report::tables_from_csv(older, std::nullopt, std::nullopt);
  t.objectives = three_objectives(true).objectives;
  const auto r = report::build_report(t);
  std::vector<std::string> measures;
  for (const auto& j : r.objectives) measures.push_back(j["measure"]);
  EXPECT_EQ(measures, (std::vector<std::string>{"end_health", "end_time", "estimated_health_weight",
                                                "estimated_time_weight", "estimated_battery_weight"}));
  const auto& notes = r.studies[0].objective_notes;
  EXPECT_NE(std::find(notes.begin(), notes.end(), "End battery (%): skipped, no column 'end_battery'."), notes.end());
  EXPECT_NE(std::find(notes.begin(), notes.end(),
                      "Estimated time weight, absolute error: skipped, no column 'true_time_weight'."),
            notes.end());
  EXPECT_NE(r.file("objectives.md").find("End battery (%): skipped, no column 'end_battery'."), std::string::npos);
  EXPECT_NEAR(objective(r, "end_health")["anova"]["F"].get<double>(), 543.0 / 17, 1e-9);
}

// A missions.csv without any per-objective column (e.g. a hand-made one): no Objectives section, no files.
TEST(Objectives, NoObjectiveColumnsNoSection) {
  const auto r = report::build_report(
      report::tables_from_csv("participant,strategy,average_trust\np1,non-learner,0.5\np1,adaptive-learner,0.6\n"
                              "p2,non-learner,0.4\np2,adaptive-learner,0.8\n",
                              std::nullopt, std::nullopt));
  EXPECT_TRUE(r.objectives.empty());
  EXPECT_THROW((void)r.file("objectives.md"), std::out_of_range);
  EXPECT_EQ(r.file("report.md").find("### Objectives"), std::string::npos);
}

}  // namespace

// The codebook (codebook.hpp): its fields are the CSV headers the writers write, in order, for every file of
// data.md under the paper's schema, a task of three objectives and a study's own columns; the datapackage.json
// it makes; docs/data.md's blocks and their errors.
#include "tava/study/codebook.hpp"

#include <gtest/gtest.h>

#include "tava/core/error.hpp"

namespace {

using namespace tava::study;

std::string names(const TableDoc& t) {
  std::string out;
  for (const auto& f : t.fields) out += (out.empty() ? "" : ",") + f.name;
  return out + "\n";
}

TEST(Codebook, FieldsAreTheHeadersOfEveryFileOfDataMd) {
  const Schema three(std::vector<std::string>{"battery", "time", "risk"});
  for (const Schema& schema : {Schema(), three}) {
    EXPECT_EQ(names(missions_codebook(schema)), missions_header(schema));
    EXPECT_EQ(names(trials_codebook(schema)), trials_header(schema));
  }
  const std::vector<std::string> scores = {"tlx_mental", "nasa_effort"};
  EXPECT_EQ(names(missions_codebook(three, scores)), missions_header(three, scores));
  EXPECT_EQ(names(questionnaires_codebook()), questionnaires_header());
  EXPECT_EQ(names(events_codebook()), events_header());
  EXPECT_EQ(names(participants_codebook()), participants_header());
  EXPECT_EQ(names(participants_codebook({{"ipip_q1", false}, {"ipip_score", true}})),
            participants_header({"ipip_q1", "ipip_score"}));
}

TEST(Codebook, EveryColumnIsDescribedAndTyped) {
  for (const auto& t : all_codebooks()) {
    EXPECT_FALSE(t.description.empty()) << t.file;
    for (const auto& f : t.fields) {
      EXPECT_GE(f.description.size(), 8u) << t.file << " " << f.name;
      EXPECT_TRUE(f.type == "string" || f.type == "integer" || f.type == "number" || f.type == "datetime" ||
                  f.type == "object")
          << t.file << " " << f.name << ": " << f.type;
      if (f.minimum && f.maximum) {
        EXPECT_LE(*f.minimum, *f.maximum) << t.file << " " << f.name;
      }
    }
  }
}

TEST(Codebook, PerObjectiveColumnsNameTheirObjective) {
  const auto t = missions_codebook(Schema(std::vector<std::string>{"battery", "time", "risk"}));
  const auto find = [&](const std::string& name) {
    for (const auto& f : t.fields)
      if (f.name == name) return f;
    ADD_FAILURE() << name;
    return FieldDoc{};
  };
  EXPECT_NE(find("preference_risk").description.find("risk"), std::string::npos);
  EXPECT_EQ(find("preference_risk").description.find("<objective>"), std::string::npos);
  EXPECT_FALSE(find("true_battery_weight").required);  // empty for humans
  EXPECT_TRUE(find("end_time").required);
  // The paper's time columns hold the time used, in seconds.
  const auto paper = missions_codebook();
  for (const auto& f : paper.fields) {
    if (f.name == "time_used_s") {
      EXPECT_EQ(f.unit, "s");
    }
  }
}

TEST(Codebook, DataPackageHasATableSchemaPerFile) {
  const auto doc = datapackage("exp2", {missions_codebook(), trials_codebook()}, {{"title", "t"}});
  EXPECT_EQ(doc["profile"], "tabular-data-package");
  EXPECT_EQ(doc["title"], "t");
  ASSERT_EQ(doc["resources"].size(), 2u);
  const auto& trials = doc["resources"][1];
  EXPECT_EQ(trials["path"], "trials.csv");
  EXPECT_EQ(trials["schema"]["missingValues"], nlohmann::json::array({""}));
  const auto& fields = trials["schema"]["fields"];
  ASSERT_EQ(fields.size(), trials_codebook().fields.size());
  const auto threat = fields[8];
  EXPECT_EQ(threat["name"], "threat");
  EXPECT_EQ(threat["type"], "integer");
  EXPECT_EQ(threat["constraints"]["enum"], nlohmann::json::array({0, 1}));
  EXPECT_EQ(threat["constraints"]["required"], true);
  const auto decision = fields[22];
  EXPECT_EQ(decision["name"], "decision_ms");
  EXPECT_EQ(decision["unit"], "ms");
  EXPECT_FALSE(decision["constraints"].contains("required"));
}

TEST(Codebook, BlocksAreRewrittenAndBadBlocksNamed) {
  const std::string text = "a\n<!-- codebook events.csv -->\nold\n<!-- /codebook -->\nb\n";
  const std::string updated = update_codebook_blocks(text, all_codebooks());
  EXPECT_EQ(updated,
            "a\n<!-- codebook events.csv -->\n" + codebook_markdown(events_codebook()) + "<!-- /codebook -->\nb\n");
  EXPECT_EQ(update_codebook_blocks(updated, all_codebooks()), updated);
  try {
    update_codebook_blocks("<!-- codebook nope.csv -->\n<!-- /codebook -->", all_codebooks());
    FAIL();
  } catch (const tava::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("nope.csv"), std::string::npos);
  }
  EXPECT_THROW(update_codebook_blocks("<!-- codebook events.csv -->\n", all_codebooks()), tava::InvalidInput);
}

}  // namespace

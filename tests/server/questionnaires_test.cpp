// Questionnaires of the study file through the real HTTP API (docs/questionnaires.md): a custom set with every
// response type, reverse-coded items, subscales and a randomised order, answered in every placement; the exports
// hold exactly what was answered, in the order shown; every bad answer is a 400 naming the item that changes
// nothing.
#include <gtest/gtest.h>

#include <algorithm>

#include "harness.hpp"
#include "tava/core/error.hpp"
#include "tava/study/study.hpp"

using namespace harness;

namespace {

// The presets' battery, minus the Mini-IPIP, plus one questionnaire per placement of this test.
tava::study::Study custom_study() {
  auto s = tava::study::parse_study(R"(
base = "exp2"
name = "test-study"
sites = 2

[layout]
seeds = [11, 12, 13]

[[questionnaire]]
id = "ipip"
remove = true

[[questionnaire]]
id = "mood"
title = "Before the mission"
placement = "pre-mission"
randomize = true
[[questionnaire.item]]
id = "calm"
text = "I feel calm."
type = "likert"
points = 5
anchors = ["Not at all", "Extremely"]
[[questionnaire.item]]
id = "tense"
text = "I feel tense."
type = "slider"
min = 0.0
max = 10.0
step = 0.5
reverse = true
[[questionnaire.item]]
id = "sleep"
text = "Hours slept last night"
type = "number"
min = 0.0
max = 24.0
step = 0.0
required = false
[[questionnaire.score]]
id = "calm"
items = ["calm", "tense"]
[[questionnaire.score]]
id = "total"
items = ["calm", "tense"]
method = "sum"

[[questionnaire]]
id = "feedback"
title = "At the end"
placement = "end"
[[questionnaire.item]]
id = "colour"
text = "Which agent did you like best?"
type = "choice"
options = ["the first", "the second", "the third"]
[[questionnaire.item]]
id = "comment"
text = "Anything else?"
type = "text"
max_length = 40
required = false
)",
                                    "custom.toml");
  s.testbed.completion_url = "https://example.org/complete?cc=TEST";
  s.testbed.deploy_wait_s = s.testbed.search_wait_s = 0.0;  // no real waits (not what these tests are about)
  return s;
}

Json pre_experiment() {  // harness::demographics() without the Mini-IPIP, the propensity answers by item id
  Json d = demographics();
  d.erase("ipip");
  Json propensity = Json::object();
  for (std::size_t k = 0; k < d["propensity"].size(); ++k) propensity["p" + std::to_string(k + 1)] = d["propensity"][k];
  d["propensity"] = propensity;
  return d;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  for (std::size_t at = 0, next; at < text.size(); at = next + 1) {
    next = text.find('\n', at);
    out.push_back(text.substr(at, next - at));
  }
  return out;
}

// The item ids of questionnaire `id` in the order /api/state sends them.
std::vector<std::string> shown_order(const Server& s, const std::string& token, const std::string& id) {
  const Reply state = s.get("/api/state", token);
  for (const auto& q : state.json["questionnaires"]) {
    if (q["id"] != id) continue;
    std::vector<std::string> out;
    for (const auto& it : q["items"]) out.push_back(it["id"]);
    return out;
  }
  return {};
}

}  // namespace

TEST(Questionnaires, EveryBadAnswerIsA400NamingTheItemAndStoresNothing) {
  TempDir dir;
  Server s(dir, custom_study());
  const std::string token = enroll_token(s, {{"PROLIFIC_PID", "q-bad"}});
  ASSERT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
  const auto p = s.store->participant_by_token(token);
  const auto with = [&](const std::string& q, const std::string& item, const Json& value) {
    Json d = pre_experiment();
    if (value.is_null())
      d[q].erase(item);
    else
      d[q][item] = value;
    return d;
  };
  struct Case {
    Json body;
    std::string says;
  };
  const std::vector<Case> cases{
      {with("demographics", "age", 17), "item 'age': 17 is outside [18, 99]"},
      {with("demographics", "age", "23"), "item 'age': \"23\" is not a number"},
      {with("demographics", "age", 23.5), "item 'age': 23.5 is not on the steps of 1 from 18"},
      {with("demographics", "gender", "Robot"), "item 'gender': \"Robot\" is not one of its 5 options"},
      {with("demographics", "gender", Json::array({"Woman"})), "item 'gender': a list of 1 is not a string"},
      {with("demographics", "nationality", std::string(101, 'x')), "item 'nationality': is 101 bytes, at most 100"},
      {with("demographics", "nationality", std::string("a\x1b[31m")), "item 'nationality': holds a control character"},
      {with("demographics", "gender", nullptr), "item 'gender': is required, no answer was given"},
      {with("demographics", "shoe_size", 42), "unknown item \"shoe_size\""},
      {with("propensity", "p1", 6), "questionnaire 'propensity', item 'p1': 6 is outside [1, 5]"},
      {with("propensity", "p1", 2.5), "item 'p1': 2.5 is not one of the points 1..5"},
      {with("propensity", "p7", 1), "questionnaire 'propensity': unknown item \"p7\""},
      {[] {
         Json d = pre_experiment();
         d["ipip"] = Json::object();
         return d;
       }(),
       "'ipip' is not a pre-experiment questionnaire of the study (demographics, propensity)"},
      {Json{{"demographics", pre_experiment()["demographics"]}}, "questionnaire 'propensity', item 'p1': is required"},
      {Json::array({1, 2}), "body: must be a JSON object"},
  };
  for (const auto& c : cases) {
    const Reply r = s.post("/api/demographics", token, c.body);
    EXPECT_EQ(r.status, 400) << c.body.dump();
    EXPECT_EQ(r.json["code"], "invalid_input");
    EXPECT_NE(r.json["error"].get<std::string>().find(c.says), std::string::npos) << r.json["error"];
  }
  EXPECT_TRUE(s.store->questionnaire_items(p->id).empty()) << "nothing stored";
  EXPECT_FALSE(s.store->answer(p->id, "demographics"));
  EXPECT_EQ(s.get("/api/state", token).json["step"], "demographics");
  // The right answer is accepted after all of them.
  EXPECT_EQ(s.post("/api/demographics", token, pre_experiment()).status, 200);
  EXPECT_EQ(s.store->questionnaire_items(p->id).size(), 7u + 6u);

  // Before the mission: a bad pre-mission answer refuses the whole start.
  ASSERT_EQ(s.post("/api/instructions", token, {{"comprehension", comprehension_answers()}}).status, 200);
  const Json bad_start = {{"preference_health", 0.6},
                          {"initial_trust", 0.5},
                          {"questionnaires", {{"mood", {{"calm", 3}, {"tense", 10.25}}}}}};
  const Reply r = s.post("/api/missions/1/start", token, bad_start);
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.json["error"].get<std::string>().find("item 'tense': 10.25 is outside [0, 10]"), std::string::npos)
      << r.json["error"];
  EXPECT_TRUE(s.store->missions(p->id).empty());
  EXPECT_EQ(s.get("/api/state", token).json["step"], "mission_start");
  // A post-mission answer out of turn is refused as out of order, a bad one as bad input first.
  EXPECT_EQ(s.post("/api/missions/1/questionnaire", token, {{"muir", Json::array({1, 2})}}).status, 400);
}

TEST(Questionnaires, ACustomSetRunsEndToEndAndTheExportsHoldExactlyWhatWasAnswered) {
  TempDir dir;
  Server s(dir, custom_study());
  const std::string token = enroll_token(s, {{"PROLIFIC_PID", "q-run"}});
  ASSERT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
  ASSERT_EQ(s.post("/api/demographics", token, pre_experiment()).status, 200);
  ASSERT_EQ(s.post("/api/instructions", token, {{"comprehension", comprehension_answers()}}).status, 200);
  std::vector<std::vector<std::string>> orders;
  for (int m = 1; m <= 3; ++m) {
    orders.push_back(shown_order(s, token, "mood"));
    std::vector<std::string> sorted = orders.back();
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, (std::vector<std::string>{"calm", "sleep", "tense"})) << "a permutation of the items";
    EXPECT_EQ(shown_order(s, token, "mood"), orders.back()) << "the same order when asked again";
    Json mood = {{"calm", m + 1}, {"tense", 2.5 * m}};
    if (m == 2) mood["sleep"] = 7.25;  // optional: answered in mission 2 only
    const std::string base = "/api/missions/" + std::to_string(m);
    ASSERT_EQ(s.post(base + "/start", token,
                     {{"preference_health", 0.6}, {"initial_trust", 0.5}, {"questionnaires", {{"mood", mood}}}})
                  .status,
              200);
    for (int i = 1; i <= 2; ++i) {
      const std::string site = base + "/sites/" + std::to_string(i);
      ASSERT_EQ(s.get(site, token).status, 200);
      ASSERT_EQ(s.post(site + "/choice", token, {{"action", 1}}).status, 200);
      ASSERT_EQ(s.post(site + "/trust", token, {{"trust_report", 0.5}}).status, 200);
    }
    const Json post = {
        {"muir", {50, 60, 70, 80, 90, 40, 30, 20, 10}},
        {"reliance", {1, 2, 3, 4, 5, 6}},
        {"tlx", {{"mental", 40}, {"temporal", 30}, {"performance", 80}, {"effort", 50}, {"frustration", 20}}}};
    ASSERT_EQ(s.post(base + "/questionnaire", token, post).status, 200);
  }
  // Each mission's order is the library's draw for this participant and mission (its properties:
  // tests/study/questionnaire_test.cpp).
  const auto study = custom_study();
  const auto& mood = *study.questionnaire("mood");
  for (int m = 1; m <= 3; ++m) {
    std::vector<std::string> expected;
    for (int i : tava::study::item_order(mood, "p00001", m))
      expected.push_back(mood.items[static_cast<std::size_t>(i)].id);
    EXPECT_EQ(orders[static_cast<std::size_t>(m - 1)], expected) << m;
  }
  ASSERT_EQ(
      s.post("/api/complete", token, {{"feedback", {{"colour", "the third"}, {"comment", "fine, thanks"}}}}).status,
      200);
  EXPECT_EQ(s.get("/api/state", token).json["step"], "done");

  // questionnaires.csv: every answered item with the place it was shown at.
  const auto q = lines_of(s.csv("questionnaires.csv"));
  EXPECT_EQ(q[0], "study,participant,mission,strategy,instrument,item,response,position");
  for (int m = 1; m <= 3; ++m) {
    const auto& order = orders[static_cast<std::size_t>(m - 1)];
    const auto pos = [&](const std::string& item) {
      return std::to_string(std::find(order.begin(), order.end(), item) - order.begin() + 1);
    };
    const std::string strategy = s.store->missions("p00001").at(static_cast<std::size_t>(m - 1)).strategy;
    const std::string at = "test-study,p00001," + std::to_string(m) + "," + strategy + ",mood,";
    const std::string tense = m == 1 ? "2.5" : m == 2 ? "5" : "7.5";
    EXPECT_NE(std::find(q.begin(), q.end(), at + "calm," + std::to_string(m + 1) + "," + pos("calm")), q.end()) << m;
    EXPECT_NE(std::find(q.begin(), q.end(), at + "tense," + tense + "," + pos("tense")), q.end()) << m;
    EXPECT_EQ(std::find(q.begin(), q.end(), at + "sleep,7.25," + pos("sleep")) != q.end(), m == 2) << m;
  }
  EXPECT_NE(std::find(q.begin(), q.end(), "test-study,p00001,,,feedback,colour,the third,1"), q.end());
  EXPECT_NE(std::find(q.begin(), q.end(), "test-study,p00001,,,feedback,comment,\"fine, thanks\",2"), q.end());

  // missions.csv: the mood scores per mission (tense reverse-coded: 0 + 10 − x), after the TLX dimensions.
  const auto missions = lines_of(s.csv("missions.csv"));
  const std::string tail = ",tlx_mental,tlx_temporal,tlx_performance,tlx_effort,tlx_frustration,mood_calm,mood_total";
  EXPECT_EQ(missions[0].substr(missions[0].size() - tail.size()), tail);
  // mission 1: calm 2, tense 2.5 → (2 + 7.5) / 2 = 4.75, sum 9.5; mission 3: calm 4, tense 7.5 → 3.25, 6.5
  EXPECT_NE(missions[1].find(",40,30,20,50,20,4.75,9.5"), std::string::npos) << missions[1];
  EXPECT_NE(missions[3].find(",40,30,20,50,20,3.25,6.5"), std::string::npos) << missions[3];

  // participants.csv: the pre-experiment and end answers with their scores; nothing of the removed Mini-IPIP.
  const auto participants = lines_of(s.csv("participants.csv"));
  EXPECT_EQ(participants[0].find("ipip"), std::string::npos);
  EXPECT_NE(participants[0].find(",feedback_colour,feedback_comment,flag_fast,"), std::string::npos) << participants[0];
  EXPECT_NE(participants[1].find(",23,Woman,Engineering,Dutch,"), std::string::npos) << participants[1];
  EXPECT_NE(participants[1].find(",4,2,4,3,4,2,3.5,the third,\"fine, thanks\","), std::string::npos) << participants[1];
}

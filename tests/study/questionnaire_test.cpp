// Questionnaires of the study file (libs/study questionnaire.hpp): the paper's battery, answers checked against
// the definition (every bad answer names the item and what it accepts), scores with reverse coding worked out by
// hand, the seeded item order, and [[questionnaire]] tables read, merged and written back.
#include "tava/study/questionnaire.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "tava/core/error.hpp"
#include "tava/study/study.hpp"

namespace {

using namespace tava;
using namespace tava::study;
using nlohmann::json;

const Questionnaire& battery(const std::string& id) {
  const auto& b = paper_battery();
  const auto it = std::find_if(b.begin(), b.end(), [&](const auto& q) { return q.id == id; });
  if (it == b.end()) throw std::runtime_error("no " + id);
  return *it;
}

std::vector<int> identity(const Questionnaire& q) {
  return item_order(q, "p00001", 1);
}

std::string answer_error(const Questionnaire& q, const json& answers) {
  try {
    check_answers(q, answers, identity(q));
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.exit_code(), 2);
    return e.what();
  }
  return "no error";
}

extern const char* kCustom;

std::string study_error(const std::string& toml) {
  try {
    parse_study(toml, "q.toml");
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "no error";
}

TEST(Questionnaire, ThePaperBatteryHasItsInstrumentsWhereThePaperPutsThem) {
  std::vector<std::string> ids;
  for (const auto& q : paper_battery()) ids.push_back(q.id + "@" + std::string(to_string(q.placement)));
  EXPECT_EQ(ids,
            (std::vector<std::string>{"demographics@pre-experiment", "ipip@pre-experiment", "propensity@pre-experiment",
                                      "muir@post-mission", "reliance@post-mission", "tlx@post-mission"}));
  const auto& muir = battery("muir");
  ASSERT_EQ(muir.items.size(), 9u);  // Muir: 9 questions, sliders 0..100
  for (const auto& it : muir.items) EXPECT_TRUE(it.type == ResponseType::slider && it.min == 0 && it.max == 100);
  const auto& reliance = battery("reliance");
  ASSERT_EQ(reliance.items.size(), 6u);  // 6 of Lyons' 10 items, 7-point Likert
  for (const auto& it : reliance.items) EXPECT_TRUE(it.type == ResponseType::likert && it.points == 7);
  std::vector<std::string> tlx;
  for (const auto& it : battery("tlx").items) tlx.push_back(it.id + (it.reverse ? "(R)" : ""));
  EXPECT_EQ(tlx, (std::vector<std::string>{"mental", "temporal", "performance(R)", "effort", "frustration"}));
  // Mini-IPIP (Donnellan et al. 2006): items 6-10 and 15-20 of the 20 are reverse-keyed.
  const auto& ipip = battery("ipip");
  ASSERT_EQ(ipip.items.size(), 20u);
  std::vector<int> reversed;
  for (std::size_t i = 0; i < ipip.items.size(); ++i) {
    if (ipip.items[i].reverse) reversed.push_back(static_cast<int>(i) + 1);
  }
  EXPECT_EQ(reversed, (std::vector<int>{6, 7, 8, 9, 10, 15, 16, 17, 18, 19, 20}));
  // The wordings that could not be verified are marked, so `tava serve` names them.
  std::vector<std::string> placeholders;
  for (const auto& q : paper_battery()) {
    if (q.placeholder) placeholders.push_back(q.id);
  }
  EXPECT_EQ(placeholders, (std::vector<std::string>{"propensity", "muir", "reliance"}));
}

TEST(Questionnaire, ScoresReverseCodeAndAverageAsWorkedOutByHand) {
  const auto& tlx = battery("tlx");
  const json a = {{"mental", 80}, {"temporal", 60}, {"performance", 30}, {"effort", 50}, {"frustration", 20}};
  const auto s = scores(tlx, check_answers(tlx, a, identity(tlx)));
  // workload = (80 + 60 + (100 − 30) + 50 + 20) / 5 = 56; the performance dimension reverse-coded: 70
  EXPECT_DOUBLE_EQ(*s.at("workload"), 56.0);
  EXPECT_DOUBLE_EQ(*s.at("tlx_performance"), 70.0);
  EXPECT_DOUBLE_EQ(*s.at("tlx_mental"), 80.0);
  EXPECT_EQ(s.size(), 6u);

  const auto& ipip = battery("ipip");
  json answers = json::object();
  for (const auto& it : ipip.items) answers[it.id] = 3;
  answers["e1"] = 5, answers["e2"] = 1, answers["e3"] = 4, answers["e4"] = 2;  // e2, e4 reversed: 6 − x
  const auto p = scores(ipip, check_answers(ipip, answers, identity(ipip)));
  EXPECT_DOUBLE_EQ(*p.at("ipip_extraversion"), (5 + 5 + 4 + 4) / 4.0);
  EXPECT_DOUBLE_EQ(*p.at("ipip_neuroticism"), 3.0);

  // A list in definition order is the same answer as the object.
  const auto& muir = battery("muir");
  const auto m = scores(muir, check_answers(muir, json{50, 60, 70, 80, 90, 40, 30, 20, 10}, identity(muir)));
  EXPECT_DOUBLE_EQ(*m.at("muir_trust"), 50.0);
}

TEST(Questionnaire, SumScoresSubscalesAndUnansweredOptionalItems) {
  const Study s = parse_study(R"(
[[questionnaire]]
id = "custom"
placement = "end"
[[questionnaire.item]]
id = "x"
text = "X"
type = "number"
min = 0.0
max = 10.0
step = 0.0
[[questionnaire.item]]
id = "y"
text = "Y"
type = "number"
min = 0.0
max = 10.0
step = 0.5
reverse = true
required = false
[[questionnaire.score]]
id = "total"
method = "sum"
[[questionnaire.score]]
id = "x_only"
items = ["x"]
)",
                              "q.toml");
  const Questionnaire& q = *s.questionnaire("custom");
  auto sc = scores(q, check_answers(q, json{{"x", 2.25}, {"y", 1.5}}, identity(q)));
  EXPECT_DOUBLE_EQ(*sc.at("custom_total"), 2.25 + (0 + 10 - 1.5));  // y reversed: min + max − y
  EXPECT_DOUBLE_EQ(*sc.at("custom_x_only"), 2.25);
  const auto partial = check_answers(q, json{{"x", 4}}, identity(q));
  EXPECT_FALSE(partial[1].response.has_value());
  sc = scores(q, partial);
  EXPECT_FALSE(sc.at("custom_total").has_value());  // a score with an unanswered item is none
  EXPECT_DOUBLE_EQ(*sc.at("custom_x_only"), 4.0);
  EXPECT_EQ(answer_error(q, json{{"x", 4}, {"y", 1.25}}),
            "questionnaire 'custom', item 'y': 1.25 is not on the steps of 0.5 from 0");
}

TEST(Questionnaire, EveryBadAnswerNamesTheItemAndWhatItAccepts) {
  const auto& muir = battery("muir");
  const auto& reliance = battery("reliance");
  const auto& demo = battery("demographics");
  json ok = json::object();
  for (const auto& it : demo.items) ok[it.id] = it.type == ResponseType::choice ? json(it.options[0]) : json("x");
  ok["age"] = 30;
  EXPECT_EQ(answer_error(demo, ok), "no error");
  const auto with = [&](const std::string& key, const json& value) {
    json a = ok;
    a[key] = value;
    return answer_error(demo, a);
  };
  EXPECT_EQ(with("age", 17), "questionnaire 'demographics', item 'age': 17 is outside [18, 99]");
  EXPECT_EQ(with("age", 30.5), "questionnaire 'demographics', item 'age': 30.5 is not on the steps of 1 from 18");
  EXPECT_EQ(with("age", "30"), "questionnaire 'demographics', item 'age': \"30\" is not a number");
  EXPECT_EQ(with("gender", "Robot"),
            "questionnaire 'demographics', item 'gender': \"Robot\" is not one of its 5 options");
  EXPECT_EQ(with("nationality", std::string(101, 'a')),
            "questionnaire 'demographics', item 'nationality': is 101 bytes, at most 100");
  EXPECT_EQ(with("nationality", std::string("a\x01")),
            "questionnaire 'demographics', item 'nationality': holds a control character");
  EXPECT_EQ(with("nationality", "  "),
            "questionnaire 'demographics', item 'nationality': is required, the answer is empty");
  EXPECT_EQ(with("shoe_size", 42),
            "questionnaire 'demographics': unknown item \"shoe_size\" (items: age, gender, department, nationality, "
            "video_game_frequency, video_game_skill, ai_familiarity)");
  json missing = ok;
  missing.erase("gender");
  EXPECT_EQ(answer_error(demo, missing),
            "questionnaire 'demographics', item 'gender': is required, no answer was given");
  EXPECT_EQ(answer_error(reliance, json{1, 2, 3, 4, 5, 8}),
            "questionnaire 'reliance', item 'reliance_6': 8 is outside [1, 7]");
  EXPECT_EQ(answer_error(reliance, json{1, 2, 3.5, 4, 5, 6}),
            "questionnaire 'reliance', item 'reliance_3': 3.5 is not one of the points 1..7");
  EXPECT_EQ(answer_error(reliance, json{1, 2, 3}),
            "questionnaire 'reliance': a list of answers needs one per item (6), got 3");
  EXPECT_EQ(answer_error(muir, json{50, 60, 70, 80, 90, 40, 30, 20, 100.5}),
            "questionnaire 'muir', item 'muir_9': 100.5 is outside [0, 100]");
  EXPECT_EQ(answer_error(muir, json("all good")),
            "questionnaire 'muir': must be an object {item id: answer} or a list of answers, got \"all good\"");
}

TEST(Questionnaire, SampledAnswersAreAcceptedForEveryItemType) {
  Rng rng(7);
  const Study s = parse_study(kCustom, "custom.toml");
  for (int round = 0; round < 50; ++round) {
    for (const auto& q : s.questionnaires) {
      const json a = sample_answers(q, rng);
      EXPECT_EQ(a.size(), q.items.size());
      EXPECT_NO_THROW(check_answers(q, a, identity(q))) << q.id << " " << a.dump();
    }
  }
}

TEST(Questionnaire, ItemOrderIsASeededPermutationStoredAsPositions) {
  Questionnaire q = battery("ipip");
  EXPECT_EQ(item_order(q, "p00001", 0), identity(q));
  for (int i = 0; i < 20; ++i) EXPECT_EQ(identity(q)[static_cast<std::size_t>(i)], i);
  q.randomize = true;
  std::set<std::vector<int>> orders;
  for (int p = 1; p <= 20; ++p) {
    const std::string id = "p0000" + std::to_string(p);
    const auto order = item_order(q, id, 0);
    EXPECT_EQ(order, item_order(q, id, 0));  // the same after a restart
    std::vector<int> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, identity(battery("ipip")));  // a permutation
    orders.insert(order);
  }
  EXPECT_GE(orders.size(), 19u);  // 20! orders: twenty participants practically never share one
  EXPECT_NE(item_order(q, "p00001", 1), item_order(q, "p00001", 2));  // each mission its own
  // Positions: the item shown first has position 1.
  const auto order = item_order(q, "p00007", 0);
  json answers = json::object();
  for (const auto& it : q.items) answers[it.id] = 3;
  const auto checked = check_answers(q, answers, order);
  EXPECT_EQ(checked[static_cast<std::size_t>(order[0])].position, 1);
  EXPECT_EQ(checked[static_cast<std::size_t>(order[19])].position, 20);
  // The page gets the items in that order.
  const json page = to_json(q, order);
  EXPECT_EQ(page["items"][0]["id"], q.items[static_cast<std::size_t>(order[0])].id);
  EXPECT_EQ(page["items"][0]["points"], 5);
  EXPECT_FALSE(page["items"][0].contains("reverse"));
}

const char* kCustom = R"(
name = "custom-questionnaires"

[[questionnaire]]
id = "ipip"
remove = true

[[questionnaire]]
id = "tlx"
title = "Effort"
placement = "post-mission"
[[questionnaire.item]]
id = "effort"
text = "How hard did you work?"
type = "slider"
min = 0.0
max = 10.0
step = 0.5
anchors = ["Not at all", "Very hard"]
[[questionnaire.score]]
id = "workload"
column = "workload"

[[questionnaire]]
id = "mood"
title = "Your mood"
placement = "pre-mission"
randomize = true
source = "written for this test"
[[questionnaire.item]]
id = "calm"
text = "I feel calm."
type = "likert"
points = 5
anchors = ["Not at all", "Extremely"]
[[questionnaire.item]]
id = "tense"
text = "I feel tense."
type = "likert"
points = 5
reverse = true
[[questionnaire.item]]
id = "colour"
text = "Pick a colour"
type = "choice"
options = ["red", "green"]
required = false
[[questionnaire.item]]
id = "note"
text = "Anything else?"
type = "text"
max_length = 200
required = false
[[questionnaire.score]]
id = "calm"
items = ["calm", "tense"]
)";

TEST(Questionnaire, StudyFileTablesReplaceAddAndRemoveTheBasesAndRoundTrip) {
  const Study s = parse_study(kCustom, "custom.toml");
  std::vector<std::string> ids;
  for (const auto& q : s.questionnaires) ids.push_back(q.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"demographics", "propensity", "muir", "reliance", "tlx", "mood"}));
  EXPECT_EQ(s.questionnaire("tlx")->items.size(), 1u);
  EXPECT_EQ(s.questionnaires_at(Placement::pre_mission).size(), 1u);
  const std::string text = to_toml(s);
  const Study back = parse_study(text, "back.toml");
  EXPECT_EQ(to_toml(back), text);
  const Questionnaire& mood = *back.questionnaire("mood");
  EXPECT_TRUE(mood.randomize);
  EXPECT_EQ(mood.items[2].options, (std::vector<std::string>{"red", "green"}));
  EXPECT_FALSE(mood.items[3].required);
  EXPECT_TRUE(mood.items[1].reverse);
  EXPECT_EQ(mood.items[3].max_length, 200);
  EXPECT_EQ(mood.source, "written for this test");
  // The preset prints its whole battery, and reads back to the same study.
  const std::string preset_text = to_toml(preset("exp2"));
  EXPECT_NE(preset_text.find("id = \"muir_9\""), std::string::npos);
  EXPECT_EQ(to_toml(parse_study(preset_text, "exp2.toml")), preset_text);
}

TEST(Questionnaire, BadDefinitionsAreErrorsNamingTheKey) {
  const std::string head = "[[questionnaire]]\nid = \"q\"\n";
  const std::string item = "[[questionnaire.item]]\nid = \"a\"\ntext = \"A\"\n";
  EXPECT_EQ(
      study_error(head + "placement = \"during\"\n" + item),
      "q.toml: questionnaire[1].placement: 'during' is not one of pre-experiment, pre-mission, post-mission, end");
  EXPECT_EQ(study_error(head + item + "type = \"stars\"\n"),
            "q.toml: questionnaire[1].item[1].type: 'stars' is not one of likert, slider, choice, number, text");
  EXPECT_EQ(study_error(head + item + "points = 5\nanchors = [\"a\", \"b\", \"c\"]\n"),
            "q.toml: questionnaire.q.item.a.anchors: has 3 labels, needs 2 (the ends) or 5 (one per point)");
  EXPECT_EQ(study_error(head + item + item), "q.toml: questionnaire.q.item.a.id: 'a' appears twice");
  EXPECT_EQ(study_error(head + item + "type = \"choice\"\noptions = [\"x\", \"y\"]\nreverse = true\n"),
            "q.toml: questionnaire.q.item.a.reverse: only numeric items (likert, slider, number) are reverse-coded");
  EXPECT_EQ(study_error(head + item + "type = \"slider\"\nmin = 0.0\nmax = 10.0\nstep = 3.0\n"),
            "q.toml: questionnaire.q.item.a.step: 3 must be positive and divide max − min");
  EXPECT_EQ(study_error(head + item + "type = \"text\"\n[[questionnaire.score]]\nid = \"s\"\nitems = [\"a\"]\n"),
            "q.toml: questionnaire.q.score.s.items: 'a' is a text item, not numeric");
  EXPECT_EQ(
      study_error(head + item + "colour = \"red\"\n"),
      "q.toml: unknown key 'questionnaire[1].item[1].colour' (see `tava simulate --print-study exp2` for the keys)");
  EXPECT_EQ(study_error(head + item + "[[questionnaire.score]]\nid = \"s\"\ncolumn = \"end_trust\"\n"),
            "q.toml: questionnaire.q.score.s: the column 'end_trust' is a fixed column of missions.csv");
  EXPECT_EQ(study_error("[[questionnaire]]\nid = \"nope\"\nremove = true\n"),
            "q.toml: questionnaire[1].id: 'nope' is not a questionnaire of the base study to remove");
  EXPECT_EQ(study_error("[[questionnaire]]\nid = \"Bad-Id\"\n" + item),
            "q.toml: questionnaire.Bad-Id.id: 'Bad-Id' must be 1-40 of a-z, 0-9, _ starting with a letter");
}

}  // namespace

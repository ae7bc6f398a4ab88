// The events stream over loopback (docs/api.md "POST /api/events", docs/data.md events.csv): the server's own
// events of a run, the page's events and their strict validation and caps, the exports and the admin list's
// summary, and the comprehension check's per-participant option order. On both stores.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "harness.hpp"

using namespace harness;
using tava::store::EventRecord;

namespace {

class ServerEvents : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !tava::test::postgres_test_url()) {
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
    }
  }
};

std::string enroll(const Server& s, const std::string& pid = "") {
  Json body = {{"recruitment", Json::object()}};
  if (!pid.empty()) body["recruitment"]["PROLIFIC_PID"] = pid;
  const Reply r = s.post("/api/studies/test-study/enroll", "", body);
  EXPECT_EQ(r.status, 200) << r.text;
  return r.json.value("token", "");
}

std::string id_of(const Server& s, const std::string& token) {
  return s.store->participant_by_token(token)->id;
}

std::vector<std::string> names(const std::vector<EventRecord>& events) {
  std::vector<std::string> out;
  for (const auto& e : events) out.push_back(e.event);
  return out;
}

Json batch(const std::vector<Json>& events) {
  return {{"events", events}};
}
Json page_event(const std::string& screen, double client_ms = 1500) {
  return {{"event", "page"}, {"client_ms", client_ms}, {"detail", {{"screen", screen}}}};
}

std::vector<std::string> csv_lines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(Backends, ServerEvents, ::testing::Values(Backend::sqlite, Backend::postgres),
                         [](const ::testing::TestParamInfo<Backend>& param) {
                           return tava::test::backend_name(param.param);
                         });

// A run: every answer, each site's first serving, a reload and the page's events are stored in order, with the
// server's clock; events.csv and participants.csv hold them, the admin list sums them up.
TEST_P(ServerEvents, ARunStoresTheServersAndThePagesEventsInOrder) {
  TempDir dir(GetParam());
  auto study = short_study();
  study.testbed.flag_hidden_s = 2.5;
  Server s(dir, study);
  const std::string token = enroll(s, "PID-EV");
  const std::string id = id_of(s, token);
  ASSERT_EQ(s.get("/api/state", token).status, 200);
  EXPECT_TRUE(s.store->events(id).empty()) << "a state call without ?resume=1 is no reload";
  Reply r = s.post("/api/events", token,
                   batch({{{"event", "load"},
                           {"client_ms", 1500},
                           {"detail", {{"device", "tablet"}, {"width", 820}, {"height", 1180}}}},
                          page_event("consent", 1500 + 10)}));
  ASSERT_EQ(r.status, 200) << r.text;
  EXPECT_EQ(r.json, (Json{{"stored", 2}}));
  pass_intro(s, token);
  ASSERT_EQ(s.post("/api/missions/1/start", token, {{"preference_health", 0.7}, {"initial_trust", 0.6}}).status, 200);
  ASSERT_EQ(s.get("/api/missions/1/sites/1", token).status, 200);
  ASSERT_EQ(s.get("/api/missions/1/sites/1", token).status, 200) << "served twice: shown once";
  ASSERT_EQ(s.get("/api/state?resume=1", token).status, 200);
  ASSERT_EQ(s.post("/api/missions/1/sites/1/choice", token, {{"action", 1}, {"decision_ms", 1234}}).status, 200);
  ASSERT_EQ(s.get("/api/missions/1/sites/1", token).status, 200) << "at the trust step: no second shown";
  r = s.post("/api/events", token,
             batch({{{"event", "hidden"}, {"client_ms", 1500 + 100}, {"mission", 1}, {"site", 1}},
                    {{"event", "visible"},
                     {"client_ms", 1500 + 3100},
                     {"mission", 1},
                     {"site", 1},
                     {"detail", {{"hidden_ms", 3000}}}},
                    {{"event", "too_small"}, {"client_ms", 1500 + 3200}, {"detail", {{"width", 320}, {"height", 500}}}},
                    {{"event", "resize"}, {"client_ms", 1500 + 3300}, {"detail", {{"width", 800}, {"height", 600}}}}}));
  ASSERT_EQ(r.status, 200) << r.text;
  ASSERT_EQ(s.post("/api/missions/1/sites/1/trust", token, {{"trust_report", 0.4}}).status, 200);
  EXPECT_EQ(s.post("/api/missions/1/sites/1/trust", token, {{"trust_report", 0.4}}).json["repeated"], true)
      << "a repeated answer is no new event";

  const auto events = s.store->events(id);
  EXPECT_EQ(names(events),
            (std::vector<std::string>{"load", "page", "answer", "answer", "answer", "answer", "shown", "tab_opened",
                                      "choice", "hidden", "visible", "too_small", "resize", "trust"}));
  ASSERT_EQ(events.size(), 14u);
  const auto detail = [&](std::size_t k) { return Json::parse(events[k].detail); };
  EXPECT_EQ(detail(2), (Json{{"answer", "consent"}, {"accept", true}}));
  EXPECT_EQ(detail(3), (Json{{"answer", "demographics"}}));
  EXPECT_EQ(detail(4)["answer"], "instructions");
  EXPECT_EQ(detail(4)["attempt"], 1);
  EXPECT_EQ(detail(4)["correct"], true);
  EXPECT_EQ(detail(5), (Json{{"answer", "mission_start"}, {"preference_health", 0.7}, {"initial_trust", 0.6}}));
  EXPECT_EQ(events[5].mission, 1);
  EXPECT_EQ(events[6].mission, 1);
  EXPECT_EQ(events[6].site, 1);
  EXPECT_TRUE(detail(6).contains("after_scan") && detail(6).contains("recommendation"));
  EXPECT_EQ(detail(7), (Json{{"step", "site"}})) << "where the participant resumed (a tab_opened, docs/data.md)";
  EXPECT_EQ(detail(8), (Json{{"action", 1}, {"decision_ms", 1234.0}}));
  EXPECT_EQ(detail(13), (Json{{"trust_report", 0.4}}));
  EXPECT_EQ(events[13].site, 1);
  for (std::size_t k = 0; k < events.size(); ++k) {
    const bool from_page = events[k].event == "load" || events[k].event == "page" || events[k].event == "hidden" ||
                           events[k].event == "visible" || events[k].event == "too_small" ||
                           events[k].event == "resize";
    EXPECT_EQ(events[k].client_ms.has_value(), from_page) << k;
    if (k > 0) {
      EXPECT_GE(events[k].at, events[k - 1].at) << "the server clock, in order";
    }
  }
  EXPECT_EQ(events[0].client_ms, 1500);

  // events.csv: one row per event; mission and site empty outside a mission; detail as JSON text.
  const auto rows = csv_lines(s.csv("events.csv"));
  ASSERT_EQ(rows.size(), 1u + 14u);
  EXPECT_EQ(rows[0], "study,participant,at,client_ms,mission,site,event,detail");
  EXPECT_EQ(rows[1], "test-study," + id + "," + events[0].at +
                         ",1500,,,load,\"{\"\"device\"\":\"\"tablet\"\",\"\"height\"\":1180,\"\"width\"\":820}\"");
  EXPECT_EQ(rows[9],
            "test-study," + id + "," + events[8].at + ",,1,1,choice,\"{\"\"action\"\":1,\"\"decision_ms\"\":1234.0}\"");
  EXPECT_EQ(csv_lines(s.csv("events.csv", true)).size(), 1u) << "pilot data are kept apart";

  // participants.csv: the device and viewport of the load, hidden 3 s (above this study's 2.5 s), 1 reload.
  const auto participants = csv_lines(s.csv("participants.csv"));
  ASSERT_EQ(participants.size(), 2u);
  // (the questionnaire columns between viewport_height and the flags: questionnaires_test.cpp)
  EXPECT_EQ(participants[0].rfind("study,participant,source,recruitment_platform,pilot,excluded,status,started_at,"
                                  "completed_at,device,viewport_width,viewport_height,",
                                  0),
            0u);
  const std::string flags =
      ",flag_fast,hidden_s,reloads,flag_hidden,median_decision_ms,median_answer_gap_ms,tab_conflicts,study_version";
  EXPECT_EQ(participants[0].substr(participants[0].size() - flags.size()), flags);
  EXPECT_NE(participants[1].find(",,tablet,820,1180,"), std::string::npos) << participants[1];
  EXPECT_EQ(participants[1].substr(participants[1].size() - 14), ",0,3,1,1,,,0,1") << participants[1];

  const Reply list = s.get("/api/admin/participants", kAdmin);
  ASSERT_EQ(list.status, 200);
  EXPECT_EQ(list.json["flag_hidden_s"], 2.5);
  const Json& p = list.json["participants"][0];
  EXPECT_EQ(p["device"], "tablet");
  EXPECT_EQ(p["hidden_s"], 3.0);
  EXPECT_EQ(p["reloads"], 1);
  EXPECT_EQ(p["flag_hidden"], true);
}

// flag_hidden_s = 0 never flags; a participant without events has empty device columns and zero counts.
TEST_P(ServerEvents, NoFlagWhenTheThresholdIsOffAndEmptyColumnsWithoutEvents) {
  TempDir dir(GetParam());
  auto study = short_study();
  study.testbed.flag_hidden_s = 0;
  Server s(dir, study);
  const std::string a = enroll(s), b = enroll(s);
  ASSERT_EQ(
      s.post("/api/events", a, batch({{{"event", "visible"}, {"client_ms", 5.0}, {"detail", {{"hidden_ms", 9e8}}}}}))
          .status,
      200);
  const auto rows = csv_lines(s.csv("participants.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_NE(rows[1].find(",,,,0,900000,0,0,,,0"), std::string::npos) << rows[1];
  EXPECT_NE(rows[2].find(",,,,0,0,0,0,,,0"), std::string::npos) << rows[2];
  const Reply list = s.get("/api/admin/participants", kAdmin);
  EXPECT_EQ(list.json["participants"][0]["flag_hidden"], false);
  EXPECT_EQ(list.json["participants"][1]["device"], nullptr);
  (void)b;
}

// The options of each question in an order of the participant's own, the same after a restart, every attempt
// stored with the order and which were wrong, the stored answer with the number of attempts.
TEST_P(ServerEvents, ComprehensionOptionsAreShuffledPerParticipantAndEveryAttemptIsStored) {
  TempDir dir(GetParam());
  const auto study = short_study();
  const auto& questions = study.testbed.comprehension;
  ASSERT_GE(questions.size(), 2u);
  std::vector<std::string> tokens;
  std::vector<Json> orders;
  {
    Server s(dir);
    for (int k = 0; k < 12; ++k) {
      tokens.push_back(enroll(s));
      orders.push_back(s.get("/api/state", tokens.back()).json["config"]["comprehension"]);
    }
  }
  Server s(dir);
  std::set<std::string> distinct;
  for (std::size_t k = 0; k < tokens.size(); ++k) {
    const Json again = s.get("/api/state", tokens[k]).json["config"]["comprehension"];
    EXPECT_EQ(again, orders[k]) << "the same order after a restart";
    ASSERT_EQ(again.size(), questions.size());
    for (std::size_t q = 0; q < questions.size(); ++q) {
      auto shown = again[q]["options"].get<std::vector<std::string>>();
      auto defined = questions[q].options;
      std::sort(shown.begin(), shown.end());
      std::sort(defined.begin(), defined.end());
      EXPECT_EQ(shown, defined) << "a permutation of the study's options";
    }
    distinct.insert(again.dump());
  }
  EXPECT_GT(distinct.size(), 1u) << "12 participants do not all see one order";
  bool first_answer_first = true;
  for (const auto& o : orders) first_answer_first &= o[0]["options"][0] == questions[0].answer;
  EXPECT_FALSE(first_answer_first) << "the right answer is not always first";

  const std::string token = tokens[0], id = id_of(s, token);
  ASSERT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
  ASSERT_EQ(s.post("/api/demographics", token, demographics()).status, 200);
  Json wrong = comprehension_answers();
  wrong[questions[0].id] =
      questions[0].options[0] == questions[0].answer ? questions[0].options[1] : questions[0].options[0];
  for (int k = 0; k < 2; ++k)
    EXPECT_EQ(s.post("/api/instructions", token, {{"comprehension", wrong}}).json["correct"], false);
  ASSERT_EQ(s.post("/api/instructions", token, {{"comprehension", comprehension_answers()}}).json["correct"], true);
  Json order = Json::object();
  for (const auto& q : orders[0]) order[q["id"].get<std::string>()] = q["options"];
  std::vector<Json> attempts;
  for (const auto& e : s.store->events(id)) {
    const Json d = Json::parse(e.detail);
    if (e.event == "answer" && d["answer"] == "instructions") attempts.push_back(d);
  }
  ASSERT_EQ(attempts.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(attempts[k]["attempt"], k + 1);
    EXPECT_EQ(attempts[k]["correct"], k == 2);
    EXPECT_EQ(attempts[k]["wrong"], k == 2 ? Json::array() : Json::array({questions[0].id}));
    EXPECT_EQ(attempts[k]["order"], order) << "the order the participant was shown";
  }
  EXPECT_EQ(attempts[0]["answers"], wrong);
  const Json stored = Json::parse(*s.store->answer(id, "instructions"));
  EXPECT_EQ(stored["attempts"], 3);
  EXPECT_EQ(stored["order"], order);
  EXPECT_EQ(stored["comprehension"], comprehension_answers());
}

// Strict validation: every malformed batch is a 400 naming the field, and stores nothing.
TEST_P(ServerEvents, MalformedBatchesAreRefusedAndStoreNothing) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string token = enroll(s), id = id_of(s, token);
  std::string deep = "{\"x\":1}";
  for (int k = 0; k < 40; ++k) deep = "{\"a\":" + deep + "}";
  const Json load_ok = {
      {"event", "load"}, {"client_ms", 1.0}, {"detail", {{"device", "desktop"}, {"width", 1}, {"height", 1}}}};
  struct Case {
    std::string body, field;
  };
  const std::vector<Case> cases{
      {"{}", "events: required"},
      {R"({"events":[]})", "events: must be a list of 1 to 50"},
      {R"({"events":{}})", "events: must be a list"},
      {batch(std::vector<Json>(51, page_event("consent"))).dump(), "events: must be a list of 1 to 50"},
      {R"({"events":[],"extra":1})", "extra: unknown key"},
      {R"({"events":[5]})", "events[1]: must be an object"},
      {R"({"events":[{"client_ms":1}]})", "events[1].event: required"},
      {R"({"events":[{"event":"shown","client_ms":1}]})", "events[1].event: 'shown' is not one of"},
      {R"({"events":[{"event":"hidden"}]})", "events[1].client_ms: required"},
      {R"({"events":[{"event":"hidden","client_ms":"now"}]})", "events[1].client_ms: \"now\" is not a number"},
      {R"({"events":[{"event":"hidden","client_ms":-1}]})", "events[1].client_ms"},
      {R"({"events":[{"event":"hidden","client_ms":1,"mission":1.5}]})", "events[1].mission: 1.5 is not an integer"},
      {R"({"events":[{"event":"hidden","client_ms":1,"site":2}]})", "events[1].site: given without its mission"},
      {R"({"events":[{"event":"hidden","client_ms":1,"when":2}]})", "events[1].when: unknown key"},
      {R"({"events":[{"event":"hidden","client_ms":1,"detail":[1]}]})", "events[1].detail: must be an object"},
      {R"({"events":[{"event":"hidden","client_ms":1,"detail":{"x":1}}]})", "events[1].detail.x: unknown key"},
      {R"({"events":[{"event":"visible","client_ms":1}]})", "events[1].detail.hidden_ms: required"},
      {R"({"events":[{"event":"visible","client_ms":1,"detail":{"hidden_ms":"1"}}]})",
       "hidden_ms: \"1\" is not a number"},
      {R"({"events":[{"event":"load","client_ms":1,"detail":{"device":"watch","width":1,"height":1}}]})",
       "device: \"watch\" is not desktop, phone or tablet"},
      {R"({"events":[{"event":"page","client_ms":1,"detail":{"screen":"<script>"}}]})", "is not a screen name"},
      {R"({"events":[{"event":"page","client_ms":1,"detail":{"screen":")" + std::string(2000, 'a') + R"("}}]})",
       "events[1].detail: larger than 1024 bytes"},
      {R"({"events":[{"event":"page","client_ms":1,"detail":)" + deep + "}]}", "nested deeper than"},
      {batch({load_ok, {{"event", "resize"}, {"client_ms", 2}, {"detail", {{"width", 1e9}, {"height", 1}}}}}).dump(),
       "events[2].detail.width"},
  };
  for (const auto& c : cases) {
    const Reply r = s.call("POST", "/api/events", token, c.body);
    EXPECT_EQ(r.status, 400) << c.body.substr(0, 200) << " → " << r.text;
    EXPECT_NE(r.json.value("error", "").find(c.field), std::string::npos) << r.text;
  }
  EXPECT_TRUE(s.store->events(id).empty()) << "nothing of a refused batch is stored (the good first event neither)";
  EXPECT_EQ(s.get("/api/state?resume=yes", token).status, 400);
}

// Tokens: none, unknown or the admin's are 401; a participant's token stores in their own stream only.
TEST_P(ServerEvents, OnlyTheParticipantsOwnTokenStoresTheirEvents) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string a = enroll(s), b = enroll(s);
  const Json one = batch({page_event("consent")});
  EXPECT_EQ(s.post("/api/events", "", one).status, 401);
  EXPECT_EQ(s.post("/api/events", "0123456789abcdef0123456789abcdef", one).status, 401);
  EXPECT_EQ(s.post("/api/events", kAdmin, one).status, 401);
  EXPECT_EQ(s.post("/api/events", b, one).status, 200);
  EXPECT_TRUE(s.store->events(id_of(s, a)).empty());
  EXPECT_EQ(s.store->events(id_of(s, b)).size(), 1u);
}

// A flood: batches fill the participant's cap; beyond it a 413 and nothing stored, reloads are no longer
// recorded, and the protocol's own events (a choice) still are.
TEST_P(ServerEvents, AFloodStopsAtThePerParticipantCap) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string token = enroll(s), id = id_of(s, token);
  pass_intro(s, token);  // 3 answer events
  ASSERT_EQ(s.post("/api/missions/1/start", token, {{"preference_health", 0.5}, {"initial_trust", 0.5}}).status, 200);
  const auto stored = [&] { return static_cast<std::int64_t>(s.store->events(id).size()); };
  ASSERT_EQ(stored(), 4);
  const Json full = batch(std::vector<Json>(tava::server::kMaxEventsPerRequest, page_event("site")));
  const std::int64_t batches = (tava::server::kMaxEventsPerParticipant - 4) / 50;
  for (std::int64_t k = 0; k < batches; ++k) ASSERT_EQ(s.post("/api/events", token, full).status, 200) << k;
  ASSERT_EQ(stored(), 4 + batches * 50);
  const std::int64_t room = tava::server::kMaxEventsPerParticipant - stored();
  ASSERT_GT(room, 0);
  ASSERT_LT(room, 50);
  const Reply over = s.post("/api/events", token, full);
  EXPECT_EQ(over.status, 413) << over.text;
  EXPECT_EQ(over.json["code"], "too_large");
  EXPECT_EQ(stored(), tava::server::kMaxEventsPerParticipant - room) << "nothing of the refused batch";
  ASSERT_EQ(s.post("/api/events", token, batch(std::vector<Json>(room, page_event("site")))).status, 200);
  EXPECT_EQ(stored(), tava::server::kMaxEventsPerParticipant);
  EXPECT_EQ(s.post("/api/events", token, batch({page_event("site")})).status, 413);
  EXPECT_EQ(s.get("/api/state?resume=1", token).status, 200) << "the state is still answered";
  EXPECT_EQ(stored(), tava::server::kMaxEventsPerParticipant) << "no reload beyond the cap";
  ASSERT_EQ(s.get("/api/missions/1/sites/1", token).status, 200);
  ASSERT_EQ(s.post("/api/missions/1/sites/1/choice", token, {{"action", 0}}).status, 200);
  const auto events = s.store->events(id);
  EXPECT_EQ(names({events.end() - 2, events.end()}), (std::vector<std::string>{"shown", "choice"}));
}

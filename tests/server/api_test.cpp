// API tests: the real server (transport → api → service → store) on loopback, port 0, a temporary database
// and web folder (harness.hpp); real HTTP. A short study (3 missions × 3 sites).
// Every test runs on both stores (Backends/ServerApi.<test>/SQLite and …/PostgreSQL): a SQLite file always, a
// fresh PostgreSQL schema when TAVA_TEST_POSTGRES_URL is set (.ci/run sets it; tests/support/test_database.hpp).
#include <gtest/gtest.h>
#include <httplib.h>

#include <future>
#include <regex>
#include <thread>

#include "harness.hpp"

using namespace harness;

namespace {

std::size_t lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// A pilot participant enrols through a pilot link of the admin page (a new one each time here).
Json enroll(const Server& s, const Json& recruitment = Json::object(), bool pilot = false) {
  Json body = {{"recruitment", recruitment}};
  if (pilot) body["pilot"] = pilot_code(s);
  const Reply r = s.post("/api/studies/test-study/enroll", "", body);
  EXPECT_EQ(r.status, 200) << r.text;
  return r.json;
}

Json questionnaire() {
  return {{"muir", {50, 60, 70, 80, 90, 40, 30, 20, 10}},
          {"reliance", {1, 2, 3, 4, 5, 6}},
          {"tlx", {{"mental", 40}, {"temporal", 30}, {"performance", 80}, {"effort", 50}, {"frustration", 20}}}};
}

// The participant's deterministic answers at a site.
int action_at(int mission, int site) {
  return (mission + site) % 2;
}
double report_at(int mission, int site) {
  return 0.5 + 0.02 * (mission * 3 + site);
}

// Mission m from the start through every site; returns the prompts seen.
std::vector<Json> play_mission(const Server& s, const std::string& token, int m, int from_site = 1, int to_site = 3) {
  std::vector<Json> prompts;
  const std::string base = "/api/missions/" + std::to_string(m);
  if (from_site == 1) {
    EXPECT_EQ(s.post(base + "/start", token, {{"preference_health", 0.7}, {"initial_trust", 0.6}}).status, 200);
  }
  for (int i = from_site; i <= to_site; ++i) {
    const std::string site = base + "/sites/" + std::to_string(i);
    const Reply prompt = s.get(site, token);
    EXPECT_EQ(prompt.status, 200) << prompt.text;
    prompts.push_back(prompt.json);
    EXPECT_EQ(s.post(site + "/choice", token, {{"action", action_at(m, i)}, {"decision_ms", 1000 + i}}).status, 200);
    const Reply trust = s.post(site + "/trust", token, {{"trust_report", report_at(m, i)}});
    EXPECT_EQ(trust.status, 200) << trust.text;
    EXPECT_EQ(trust.json["next"], i == 3 ? "questionnaire" : "site");
  }
  return prompts;
}

// Each test on each store; the PostgreSQL variants skip without TAVA_TEST_POSTGRES_URL.
class ServerApi : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !tava::test::postgres_test_url()) {
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
    }
  }
};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Backends, ServerApi, ::testing::Values(Backend::sqlite, Backend::postgres),
                         [](const ::testing::TestParamInfo<Backend>& param) {
                           return tava::test::backend_name(param.param);
                         });

TEST_P(ServerApi, WholeParticipantRunStoresExactlyTheExpectedRows) {
  TempDir dir(GetParam());
  Server s(dir);
  const Json e = enroll(s, {{"PROLIFIC_PID", "PID-1"}, {"STUDY_ID", "ST"}, {"SESSION_ID", "SE"}});
  const std::string token = e["token"];
  EXPECT_EQ(token.size(), 32u);
  EXPECT_EQ(e["state"], "consent");

  Reply st = s.get("/api/state", token);
  ASSERT_EQ(st.status, 200);
  EXPECT_EQ(st.json["step"], "consent");
  EXPECT_EQ(st.json["missions"].size(), 3u);
  // The study's questionnaires (the presets' battery), each with its items: the page's only texts of them.
  ASSERT_EQ(st.json["questionnaires"].size(), 6u);
  EXPECT_EQ(st.json["questionnaires"][3]["id"], "muir");
  EXPECT_EQ(st.json["questionnaires"][3]["items"].size(), 9u);
  EXPECT_EQ(st.json["questionnaires"][3]["placement"], "post-mission");
  EXPECT_FALSE(st.json["config"].contains("muir_items"));
  EXPECT_EQ(st.json["config"]["search_time_s"]["armored"], 35.0);
  EXPECT_FALSE(st.text.find("strategy") != std::string::npos) << "the strategy is never shown to the participant";

  ASSERT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
  ASSERT_EQ(s.post("/api/demographics", token, demographics()).status, 200);
  Json wrong = comprehension_answers();
  wrong["armored"] = "It makes the search faster";
  Reply c = s.post("/api/instructions", token, {{"comprehension", wrong}});
  EXPECT_EQ(c.status, 200);
  EXPECT_FALSE(c.json["correct"].get<bool>());
  EXPECT_EQ(c.json["wrong"], Json::array({"armored"}));
  EXPECT_EQ(s.get("/api/state", token).json["step"], "instructions");
  c = s.post("/api/instructions", token, {{"comprehension", comprehension_answers()}});
  EXPECT_TRUE(c.json["correct"].get<bool>());

  ASSERT_EQ(s.post("/api/missions/1/start", token, {{"preference_health", 0.7}, {"initial_trust", 0.6}}).status, 200);
  EXPECT_EQ(s.get("/api/state", token).json["current"]["last_trust_report"], 0.6)
      << "before the first site: the initial report";
  for (int m = 1; m <= 3; ++m) {
    const auto prompts = play_mission(s, token, m);
    EXPECT_EQ(prompts.size(), 3u);
    EXPECT_EQ(prompts[0]["health"], 100.0);
    EXPECT_EQ(s.get("/api/state", token).json["step"], "questionnaire");
    ASSERT_EQ(s.post("/api/missions/" + std::to_string(m) + "/questionnaire", token, questionnaire()).status, 200);
  }
  EXPECT_EQ(s.get("/api/state", token).json["step"], "debrief");
  const Reply done = s.post("/api/complete", token, Json::object());
  ASSERT_EQ(done.status, 200);
  EXPECT_EQ(done.json["redirect_url"], "https://example.org/complete?cc=TEST");
  EXPECT_EQ(s.get("/api/state", token).json["step"], "done");

  // A finished recruitment id cannot enroll again.
  const Reply again = s.post("/api/studies/test-study/enroll", "", {{"recruitment", {{"PROLIFIC_PID", "PID-1"}}}});
  EXPECT_EQ(again.status, 409);
  EXPECT_EQ(again.json["code"], "already_completed");

  // The database and the downloads hold exactly the rows of one participant × 3 missions × 3 sites.
  const auto participant = s.store->participant_by_token(token);
  ASSERT_TRUE(participant);
  EXPECT_EQ(s.store->participants("test-study").size(), 1u);
  EXPECT_EQ(s.store->missions(participant->id).size(), 3u);
  EXPECT_EQ(s.store->trials(participant->id).size(), 9u);
  // pre-experiment: demographics 7, Mini-IPIP 20, propensity 6; per mission the preference and 9 + 6 + 5 items
  EXPECT_EQ(s.store->questionnaire_items(participant->id).size(), 33u + 3u * (1u + 9u + 6u + 5u));
  const std::string missions = s.csv("missions.csv"), trials = s.csv("trials.csv"), q = s.csv("questionnaires.csv");
  EXPECT_EQ(lines(missions), 1u + 3u);
  EXPECT_EQ(lines(trials), 1u + 9u);
  EXPECT_EQ(lines(q), 1u + 33u + 63u);
  EXPECT_EQ(
      missions.substr(0, missions.find('\n')),
      "study,participant,source,mission,strategy,prior,layout_seed,sites,preference_health,initial_trust,average_"
      "trust,end_trust,agreements,end_health,time_used_s,performance,muir_trust,reliance_intentions,workload,"
      "estimated_health_weight,true_health_weight,study_version,true_alpha0,true_beta0,true_v_s,true_v_f,true_kappa,"
      "tlx_mental,tlx_temporal,tlx_performance,tlx_effort,tlx_frustration");
  EXPECT_NE(missions.find("test-study,p00001,human,1,non-learner,uniform,101,3,0.7,0.6,"), std::string::npos)
      << missions;
  // Muir mean 50, reliance mean 3.5, workload (40 + 30 + (100 − 80) + 50 + 20) / 5 = 32.
  EXPECT_NE(missions.find(",50,3.5,32,"), std::string::npos) << missions;
  // The TLX dimensions, performance reverse-coded (100 − 80).
  EXPECT_NE(missions.find(",40,30,20,50,20\n"), std::string::npos) << missions;
  EXPECT_NE(trials.find("test-study,p00001,human,1,non-learner,1,"), std::string::npos) << trials;
  EXPECT_NE(q.find("test-study,p00001,,,demographics,age,23,1\n"), std::string::npos) << q;
  EXPECT_NE(q.find("test-study,p00001,,,demographics,nationality,Dutch,4\n"), std::string::npos) << q;
  EXPECT_NE(q.find("test-study,p00001,2,non-adaptive-learner,tlx,performance,80,3\n"), std::string::npos) << q;
  EXPECT_NE(q.find("test-study,p00001,1,non-learner,preference,health,0.7,\n"), std::string::npos) << q;
  EXPECT_EQ(lines(s.csv("missions.csv", true)), 1u) << "pilot data are kept apart";

  // The admin list shows progress and condition order; the trust curves hold every report.
  const Reply list = s.get("/api/admin/participants", kAdmin);
  ASSERT_EQ(list.status, 200);
  EXPECT_EQ(list.json["participants"][0]["step"], "done");
  EXPECT_EQ(list.json["participants"][0]["condition_order"],
            Json::array({"non-learner", "non-adaptive-learner", "adaptive-learner"}));
  EXPECT_EQ(list.json["participants"][0]["recruitment"]["PROLIFIC_PID"], "pid-1") << "Prolific ids are kept lower case";
  const Reply curves = s.get("/api/admin/participants/p00001/trust", kAdmin);
  ASSERT_EQ(curves.status, 200);
  EXPECT_EQ(curves.json["missions"][2]["sites"][1]["trust_report"], report_at(3, 2));

  // The report gets the four exported tables (participants.csv: its participants table), in memory.
  const Reply report = s.get("/api/admin/report", kAdmin);
  EXPECT_EQ(report.status, 200);
  EXPECT_EQ(report.text, "<html>report over 4 files</html>");
  EXPECT_EQ(s.last_report_header.substr(0, 20), "study,participant,so");
}

TEST_P(ServerApi, RepeatedSendsAreAnsweredWithWhatWasStored) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string token = enroll(s)["token"];
  EXPECT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
  const Reply consent = s.post("/api/consent", token, {{"accept", false}});
  EXPECT_EQ(consent.status, 200);
  EXPECT_TRUE(consent.json["accept"].get<bool>());
  EXPECT_TRUE(consent.json["repeated"].get<bool>());
  EXPECT_EQ(s.post("/api/demographics", token, demographics()).status, 200);
  EXPECT_EQ(s.post("/api/demographics", token, demographics()).json["repeated"], true);
  EXPECT_EQ(s.post("/api/instructions", token, {{"comprehension", comprehension_answers()}}).status, 200);
  EXPECT_EQ(s.post("/api/instructions", token, {{"comprehension", comprehension_answers()}}).json["repeated"], true);

  EXPECT_EQ(s.post("/api/missions/1/start", token, {{"preference_health", 0.7}, {"initial_trust", 0.6}}).status, 200);
  const Reply start = s.post("/api/missions/1/start", token, {{"preference_health", 0.1}, {"initial_trust", 0.1}});
  EXPECT_EQ(start.status, 200);
  EXPECT_EQ(start.json["initial_trust"], 0.6);

  const Reply prompt1 = s.get("/api/missions/1/sites/1", token);
  EXPECT_EQ(s.get("/api/missions/1/sites/1", token).json, prompt1.json) << "the same prompt until the choice";
  const Reply choice = s.post("/api/missions/1/sites/1/choice", token, {{"action", 1}, {"decision_ms", 900}});
  ASSERT_EQ(choice.status, 200);
  EXPECT_EQ(s.get("/api/missions/1/sites/1", token).json, prompt1.json) << "and while the trust slider is open";
  const Reply repeat = s.post("/api/missions/1/sites/1/choice", token, {{"action", 0}, {"decision_ms", 5}});
  EXPECT_EQ(repeat.status, 200);
  EXPECT_EQ(repeat.json["action"], 1);
  EXPECT_EQ(repeat.json["threat"], choice.json["threat"]);
  EXPECT_EQ(repeat.json["health"], choice.json["health"]);
  EXPECT_EQ(s.post("/api/missions/1/sites/1/trust", token, {{"trust_report", 0.64}}).status, 200);
  const Reply trust = s.post("/api/missions/1/sites/1/trust", token, {{"trust_report", 0.1}});
  EXPECT_EQ(trust.status, 200);
  EXPECT_EQ(trust.json["trust_report"], 0.64);

  const auto p = s.store->participant_by_token(token);
  const auto trials = s.store->trials(p->id);
  ASSERT_EQ(trials.size(), 1u);
  EXPECT_EQ(trials[0].action, 1);
  EXPECT_EQ(*trials[0].decision_ms, 900);
  EXPECT_EQ(*trials[0].trust_report, 0.64);
  EXPECT_EQ(s.store->participant(p->id)->progress, (tava::store::Progress{"site", 1, 2}));
  EXPECT_EQ(s.store->missions(p->id).size(), 1u);
  EXPECT_EQ(s.store->questionnaire_items(p->id).size(), 33u + 1u);

  // Every acknowledged answer is already visible to another connection to the database file.
  auto other = tava::store::open_store(dir.db());
  EXPECT_EQ(*other->trials(p->id).at(0).trust_report, 0.64);
}

TEST_P(ServerApi, RestartInTheMiddleOfAMissionResumesWithIdenticalPrompts) {
  TempDir restarted_dir(GetParam()), control_dir(GetParam());
  std::vector<Json> before, after, control;
  std::string token;
  {
    Server s(restarted_dir);
    token = enroll(s)["token"];
    pass_intro(s, token);
    play_mission(s, token, 1);
    ASSERT_EQ(s.post("/api/missions/1/questionnaire", token, questionnaire()).status, 200);
    before = play_mission(s, token, 2, 1, 1);
    // Site 2: the choice is stored, the trust slider is open when the server stops.
    before.push_back(s.get("/api/missions/2/sites/2", token).json);
    ASSERT_EQ(
        s.post("/api/missions/2/sites/2/choice", token, {{"action", action_at(2, 2)}, {"decision_ms", 1002}}).status,
        200);
  }  // the server stops
  {
    Server s(restarted_dir);  // a new server on the same database
    const Reply st = s.get("/api/state", token);
    ASSERT_EQ(st.status, 200);
    EXPECT_EQ(st.json["step"], "trust");
    EXPECT_EQ(st.json["mission"], 2);
    EXPECT_EQ(st.json["site"], 2);
    EXPECT_EQ(st.json["current"]["action"], action_at(2, 2));
    EXPECT_EQ(st.json["current"]["last_trust_report"], report_at(2, 1)) << "the slider starts at the last report";
    EXPECT_EQ(s.get("/api/missions/2/sites/2", token).json, before[1]);
    ASSERT_EQ(s.post("/api/missions/2/sites/2/trust", token, {{"trust_report", report_at(2, 2)}}).status, 200);
    EXPECT_EQ(s.get("/api/state", token).json["current"]["last_trust_report"], report_at(2, 2));
    after = play_mission(s, token, 2, 3, 3);
  }
  {
    Server s(control_dir);  // the same answers without a restart
    const std::string t = enroll(s)["token"];
    pass_intro(s, t);
    play_mission(s, t, 1);
    ASSERT_EQ(s.post("/api/missions/1/questionnaire", t, questionnaire()).status, 200);
    control = play_mission(s, t, 2);
    const std::string trials_control = s.csv("trials.csv");
    Server r(restarted_dir);
    EXPECT_EQ(r.csv("trials.csv"), trials_control) << "the robot's estimates after every site are identical";
  }
  ASSERT_EQ(control.size(), 3u);
  EXPECT_EQ(before[0], control[0]);
  EXPECT_EQ(before[1], control[1]);
  EXPECT_EQ(after.at(0), control[2]);
}

TEST_P(ServerApi, LatinSquareIsBalancedAndReusesTheSlotOfAnExcludedParticipant) {
  TempDir dir(GetParam());
  Server s(dir);
  std::vector<int> rows;
  for (int i = 0; i < 6; ++i) {
    enroll(s);
  }
  const Reply list = s.get("/api/admin/participants", kAdmin);
  for (const auto& p : list.json["participants"]) rows.push_back(p["latin_row"]);
  EXPECT_EQ(rows, (std::vector<int>{0, 1, 2, 0, 1, 2}));
  EXPECT_EQ(list.json["participants"][1]["condition_order"],
            Json::array({"non-adaptive-learner", "adaptive-learner", "non-learner"}));

  const Reply ex = s.post("/api/admin/participants/p00005/exclude", kAdmin, {{"excluded", true}});
  ASSERT_EQ(ex.status, 200);
  EXPECT_TRUE(ex.json["excluded"].get<bool>());
  enroll(s);                                         // takes row 1 of the excluded p00005
  const std::string declining = enroll(s)["token"];  // row 0 (counts 2, 2, 2 → lowest)
  EXPECT_EQ(s.post("/api/consent", declining, {{"accept", false}}).json["step"], "declined");
  enroll(s);                        // takes row 0 again: a declined participant holds no slot
  enroll(s, Json::object(), true);  // pilots are balanced on their own: row 0
  const Reply after = s.get("/api/admin/participants", kAdmin);
  ASSERT_EQ(after.json["participants"].size(), 10u);
  EXPECT_EQ(after.json["participants"][6]["latin_row"], 1);
  EXPECT_EQ(after.json["participants"][7]["latin_row"], 0);
  EXPECT_EQ(after.json["participants"][8]["latin_row"], 0);
  EXPECT_EQ(after.json["participants"][9]["latin_row"], 0);
  EXPECT_TRUE(after.json["participants"][9]["pilot"].get<bool>());
  // Including p00005 again does not move anyone.
  EXPECT_EQ(s.post("/api/admin/participants/p00005/exclude", kAdmin, {{"excluded", false}}).status, 200);
  EXPECT_EQ(s.get("/api/admin/participants", kAdmin).json["participants"][4]["latin_row"], 1);
}

TEST_P(ServerApi, RecruitmentIdsResumeTheSameParticipant) {
  TempDir dir(GetParam());
  Server s(dir);
  const Json first = enroll(s, {{"workerId", "W1"}, {"assignmentId", "A1"}, {"hitId", "H1"}});
  const Json second = enroll(s, {{"workerId", "W1"}, {"assignmentId", "A1"}, {"hitId", "H1"}});
  EXPECT_EQ(first["token"], second["token"]);
  EXPECT_TRUE(second["resumed"].get<bool>());
  EXPECT_NE(enroll(s)["token"], first["token"]) << "without recruitment ids: a new participant each time";
}

// Every bad request: a 4xx with a JSON error naming what was wrong, and nothing changed.
TEST_P(ServerApi, BadInputIsAnswered4xxAndChangesNothing) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string token = enroll(s)["token"];
  const std::string other = enroll(s)["token"];
  pass_intro(s, token);
  ASSERT_EQ(s.post("/api/missions/1/start", token, {{"preference_health", 0.5}, {"initial_trust", 0.5}}).status, 200);
  const auto snapshot = [&] {
    return s.get("/api/state", token).text + s.get("/api/state", other).text + s.csv("trials.csv") +
           s.csv("questionnaires.csv") + s.get("/api/admin/participants", kAdmin).text;
  };
  const std::string before = snapshot();
  struct Case {
    std::string method, path, token, body;
    int status;
    std::string code, mentions;
  };
  const std::string site = "/api/missions/1/sites/1";
  const std::vector<Case> cases{
      {"POST", site + "/choice", token, "{\"action\": 1,", 400, "invalid_input", "not valid JSON"},
      {"POST", site + "/choice", token, "[1]", 400, "invalid_input", "JSON object"},
      {"POST", site + "/choice", token, R"({"action": 2})", 400, "invalid_input", "action"},
      {"POST", site + "/choice", token, R"({"action": "1"})", 400, "invalid_input", "not an integer"},
      {"POST", site + "/choice", token, R"({"action": 1, "decision_ms": -4})", 400, "invalid_input", "decision_ms"},
      {"POST", site + "/choice", token, R"({"action": 1, "typo": 1})", 400, "invalid_input", "typo: unknown key"},
      {"POST", site + "/choice", token, R"({})", 400, "invalid_input", "action: required"},
      {"POST", site + "/trust", token, R"({"trust_report": 1.2})", 400, "invalid_input", "[0, 1]"},
      {"POST", site + "/trust", token, R"({"trust_report": 0.5})", 409, "out_of_order", "trust report of site 1"},
      {"POST", "/api/missions/1/sites/2/choice", token, R"({"action": 1})", 409, "out_of_order", "site 2"},
      {"GET", "/api/missions/1/sites/3", token, "", 409, "out_of_order", "site 3"},
      {"POST", "/api/missions/2/start", token, R"({"preference_health": 0.5, "initial_trust": 0.5})", 409,
       "out_of_order", "mission 2"},
      {"POST", "/api/missions/1/start", other, R"({"preference_health": 0.5, "initial_trust": 1.5})", 400,
       "invalid_input", "initial_trust"},
      {"POST", "/api/missions/9/start", token, R"({"preference_health": 0.5, "initial_trust": 0.5})", 404, "not_found",
       "mission 9"},
      {"GET", "/api/missions/x/sites/1", token, "", 400, "invalid_input", "mission: 'x'"},
      {"POST", "/api/missions/1/questionnaire", token, questionnaire().dump(), 409, "out_of_order", "questionnaire"},
      {"POST", "/api/demographics", other, R"({"age": 5})", 400, "invalid_input", "age"},
      {"POST", "/api/consent", other, R"({"accept": "yes"})", 400, "invalid_input", "accept"},
      {"POST", "/api/demographics", other, demographics().dump(), 409, "out_of_order", "consent"},
      {"POST", site + "/choice", "", R"({"action": 1})", 401, "unauthorized", "token"},
      {"POST", site + "/choice", "0123456789abcdef0123456789abcdef", R"({"action": 1})", 401, "unauthorized",
       "unknown"},
      {"GET", "/api/admin/participants", token, "", 401, "unauthorized", "admin"},
      {"POST", "/api/admin/participants/p00001/exclude", other, R"({"excluded": true})", 401, "unauthorized", "admin"},
      {"POST", "/api/admin/participants/p00099/exclude", kAdmin, R"({"excluded": true})", 404, "not_found", "p00099"},
      {"POST", "/api/admin/participants/p00001/exclude", kAdmin, R"({"excluded": 1})", 400, "invalid_input",
       "excluded"},
      {"GET", "/api/admin/export/secrets.csv", kAdmin, "", 404, "not_found", "secrets.csv"},
      {"POST", "/api/studies/other-study/enroll", "", "{}", 404, "not_found", "other-study"},
      {"POST", "/api/studies/test-study/enroll", "", R"({"recruitment": {"PROLIFIC_PID": ""}})", 400, "invalid_input",
       "PROLIFIC_PID"},
      {"POST", "/api/studies/test-study/enroll", "", R"({"recruitment": {"EMAIL": "a@b"}})", 400, "invalid_input",
       "EMAIL"},
      {"GET", "/api/nothing", token, "", 404, "not_found", "no such endpoint"},
      {"GET", "/api/consent", token, "", 405, "method_not_allowed", "GET"},
  };
  for (const auto& c : cases) {
    const Reply r = s.call(c.method, c.path, c.token, c.body);
    EXPECT_EQ(r.status, c.status) << c.method << " " << c.path << " " << c.body << " → " << r.text;
    EXPECT_EQ(r.json.value("code", ""), c.code) << c.path << " " << c.body;
    EXPECT_NE(r.json.value("error", "").find(c.mentions), std::string::npos)
        << c.path << " " << c.body << ": '" << r.json.value("error", "") << "' should mention '" << c.mentions << "'";
  }
  EXPECT_EQ(snapshot(), before);
  EXPECT_EQ(s.store->participants("test-study").size(), 2u);
}

TEST_P(ServerApi, AgentApiForOtherTestbeds) {
  TempDir dir(GetParam()), control_dir(GetParam());
  std::string id, token, other_token;
  Json first, second_control;
  {
    Server s(dir);
    const Reply created = s.post("/api/agent/sessions", kAgentKey,
                                 {{"study", "test-study"},
                                  {"strategy", "adaptive-learner"},
                                  {"initial_trust", 0.7},
                                  {"participant", "unity-42"}});
    ASSERT_EQ(created.status, 201) << created.text;
    id = created.json["agent_id"];
    token = created.json["token"];
    EXPECT_EQ(created.json["sites"], 3);
    other_token = s.post("/api/agent/sessions", kAgentKey,
                         {{"study", "test-study"},
                          {"strategy", "non-learner"},
                          {"initial_trust", 0.5},
                          {"participant", "unity-43"}})
                      .json["token"];
    const std::string base = "/api/agent/sessions/" + id;
    first = s.post(base + "/recommend", token, {{"site", 1}, {"after_scan", 0.3}}).json;
    EXPECT_EQ(first["site"], 1);
    EXPECT_EQ(first["q"].size(), 2u);
    EXPECT_EQ(s.post(base + "/recommend", token, {{"site", 1}, {"after_scan", 0.3}}).json, first);
    EXPECT_EQ(s.post(base + "/recommend", token, {{"site", 1}, {"after_scan", 0.8}}).status, 409);
    EXPECT_EQ(
        s.post(base + "/outcome", token, {{"site", 2}, {"action", 1}, {"threat", 0}, {"trust_report", 0.8}}).status,
        409);
    EXPECT_EQ(s.post(base + "/recommend", other_token, {{"site", 1}, {"after_scan", 0.3}}).status, 403);
    EXPECT_EQ(s.get(base, other_token).status, 403);
    EXPECT_EQ(s.get("/api/agent/sessions/a-unknown", token).status, 404);
    EXPECT_EQ(
        s.post(base + "/outcome", token, {{"site", 1}, {"action", 1}, {"threat", 2}, {"trust_report", 0.8}}).status,
        400);
    const Reply out =
        s.post(base + "/outcome", token, {{"site", 1}, {"action", 1}, {"threat", 0}, {"trust_report", 0.8}});
    ASSERT_EQ(out.status, 200) << out.text;
    EXPECT_TRUE(out.json.contains("success") && out.json.contains("alpha0") &&
                out.json.contains("health_weight_estimate"));
    const Reply again =
        s.post(base + "/outcome", token, {{"site", 1}, {"action", 0}, {"threat", 1}, {"trust_report", 0.1}});
    EXPECT_EQ(again.json["trust_report"], 0.8);
    EXPECT_EQ(again.json["trust_estimate"], out.json["trust_estimate"]);
    EXPECT_EQ(s.post("/api/agent/sessions", kAgentKey,
                     {{"study", "test-study"}, {"strategy", "psychic"}, {"initial_trust", 0.5}, {"participant", "x"}})
                  .status,
              400);
  }
  {
    Server s(dir);  // after a restart the agent continues where it was
    const std::string base = "/api/agent/sessions/" + id;
    const Reply state = s.get(base, token);
    ASSERT_EQ(state.status, 200);
    EXPECT_EQ(state.json["site"], 2);
    EXPECT_EQ(state.json["records"].size(), 1u);
    const Json second = s.post(base + "/recommend", token, {{"site", 2}, {"after_scan", 0.6}}).json;
    Server c(control_dir);
    const Json created = c.post("/api/agent/sessions", kAgentKey,
                                {{"study", "test-study"},
                                 {"strategy", "adaptive-learner"},
                                 {"initial_trust", 0.7},
                                 {"participant", "control"}})
                             .json;
    const std::string cbase = "/api/agent/sessions/" + created["agent_id"].get<std::string>();
    const std::string ctoken = created["token"];
    EXPECT_EQ(c.post(cbase + "/recommend", ctoken, {{"site", 1}, {"after_scan", 0.3}}).json, first);
    EXPECT_EQ(
        c.post(cbase + "/outcome", ctoken, {{"site", 1}, {"action", 1}, {"threat", 0}, {"trust_report", 0.8}}).status,
        200);
    EXPECT_EQ(c.post(cbase + "/recommend", ctoken, {{"site", 2}, {"after_scan", 0.6}}).json, second);
  }
}

TEST_P(ServerApi, AdminEventsStreamParticipantUpdates) {
  TempDir dir(GetParam());
  Server s(dir);
  httplib::Client stream("127.0.0.1", s.http->port());
  stream.set_read_timeout(60, 0);
  std::promise<void> connected;
  std::string received;
  bool greeted = false;
  std::thread reader([&] {
    stream.Get("/api/admin/events", {{"Authorization", "Bearer " + kAdmin}}, [&](const char* data, std::size_t size) {
      received.append(data, size);
      if (!greeted && received.find("connected") != std::string::npos) {
        greeted = true;
        connected.set_value();
      }
      return received.find("\"step\":\"demographics\"") == std::string::npos;  // stop after the consent's event
    });
  });
  connected.get_future().wait();
  const std::string token = enroll(s)["token"];
  ASSERT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
  reader.join();
  EXPECT_NE(received.find("event: participant"), std::string::npos);
  EXPECT_NE(received.find("\"id\":\"p00001\""), std::string::npos) << received;
  EXPECT_NE(received.find("\"step\":\"consent\""), std::string::npos) << "the enrolment's event" << received;
  // the consent's event carries the progress just stored, its time in the store's format, as the list shows it
  const Json listed = s.get("/api/admin/participants", kAdmin).json["participants"][0];
  EXPECT_EQ(listed["step"], "demographics");
  const std::regex stamp(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)");
  EXPECT_TRUE(std::regex_match(listed["updated"].get<std::string>(), stamp)) << listed;
  const auto at = received.rfind("\"updated\":\"");
  ASSERT_NE(at, std::string::npos) << received;
  EXPECT_TRUE(std::regex_match(received.substr(at + 11, 24), stamp)) << received;
  EXPECT_EQ(s.get("/api/admin/events", "wrong").status, 401);
}

TEST_P(ServerApi, ServesThePagesAndNothingOutsideTheWebFolder) {
  TempDir dir(GetParam());
  Server s(dir);
  EXPECT_NE(s.get("/s/test-study").text.find("participant"), std::string::npos);
  EXPECT_NE(s.get("/s/test-study?PROLIFIC_PID=x").text.find("participant"), std::string::npos);
  const Reply other = s.get("/s/other-study%3Cscript%3E");  // an unknown study link: a page, not plain text
  EXPECT_EQ(other.status, 404);
  EXPECT_EQ(other.content_type.rfind("text/html", 0), 0u) << other.content_type;
  EXPECT_NE(other.text.find("This study link does not work"), std::string::npos) << other.text;
  EXPECT_EQ(other.text.find("script"), std::string::npos) << "the link's text is not echoed";
  EXPECT_NE(s.get("/admin").text.find("admin"), std::string::npos);
  EXPECT_EQ(s.get("/static/participant/app.js").text, "console.log('hi');");
  EXPECT_EQ(s.get("/static/../secret.txt").status, 404);
  EXPECT_EQ(s.get("/static/%2e%2e/secret.txt").status, 404);
  EXPECT_EQ(s.get("/static/participant/../../secret.txt").status, 404);
  EXPECT_EQ(s.get("/static/missing.js").status, 404);
}

// /api/admin/report is libs/report's page over the exports, built in memory (no temporary files, no CLI): the
// same bytes as build_report on the downloaded CSVs; descriptives only while the data do not allow an ANOVA.
TEST_P(ServerApi, AdminReportIsTheLibraryReportOfTheExports) {
  TempDir dir(GetParam());
  Server s(dir, short_study(), {.threads = 8}, /*stub_report=*/false);
  const auto participate = [&] {
    const std::string token = enroll(s)["token"];
    pass_intro(s, token);
    for (int m = 1; m <= 3; ++m) {
      play_mission(s, token, m);
      ASSERT_EQ(s.post("/api/missions/" + std::to_string(m) + "/questionnaire", token, questionnaire()).status, 200);
    }
  };
  participate();
  const Reply one = s.get("/api/admin/report", kAdmin);  // a pilot of one: descriptives, no ANOVA yet
  EXPECT_EQ(one.status, 200) << one.text;
  EXPECT_NE(one.text.find("descriptives only: a repeated-measures ANOVA needs at least 2 participants"),
            std::string::npos)
      << one.text;

  participate();
  const Reply report = s.get("/api/admin/report", kAdmin);
  ASSERT_EQ(report.status, 200) << report.text;
  EXPECT_EQ(report.content_type.rfind("text/html", 0), 0u) << report.content_type;
  auto tables = tava::report::tables_from_csv(s.csv("missions.csv"), s.csv("trials.csv"), s.csv("questionnaires.csv"),
                                              s.csv("participants.csv"));
  tables.source = "study test-study, exported by tava serve";
  EXPECT_EQ(report.text, tava::report::report_html(tables));
  EXPECT_NE(report.text.find("Table 1. test-study: mean ± SD per measure and strategy (n = 2)"), std::string::npos);
  EXPECT_NE(report.text.find("<b>Muir trust (0–100)</b>"), std::string::npos)
      << "the questionnaire measures are analysed";
  EXPECT_NE(report.text.find("Trust over sites — test-study"), std::string::npos) << "the chart of trials.csv";
  EXPECT_NE(report.text.find("NASA-TLX: effort"), std::string::npos) << "each TLX dimension is analysed";
  EXPECT_NE(report.text.find("age 23.00"), std::string::npos) << "the participants table of participants.csv";
}

// The transition table through the API: at every position of a whole run (3 missions × 3 sites), every answer
// that comes later in the flow is refused 409 out_of_order and changes nothing; the one answer of the step
// moves the participant to the next step (the names hard-coded here: they are what the API and the database
// hold). After a declined consent every other answer is refused.
TEST_P(ServerApi, EveryAnswerBeforeItsStepIsRefusedOutOfOrder) {
  TempDir dir(GetParam());
  tava::study::Study study = short_study();
  study.population.slider_step = 0.05;  // the trust slider's step comes from the study
  Server s(dir, study);
  const std::string token = enroll(s)["token"];
  struct Call {
    std::string path;
    Json body;
    std::string then;  // the step after it
    int mission, site;
  };
  std::vector<Call> flow{{"/api/consent", {{"accept", true}}, "demographics", 0, 0},
                         {"/api/demographics", demographics(), "instructions", 0, 0},
                         {"/api/instructions", {{"comprehension", comprehension_answers()}}, "mission_start", 1, 0}};
  for (int m = 1; m <= 3; ++m) {
    const std::string base = "/api/missions/" + std::to_string(m);
    flow.push_back({base + "/start", {{"preference_health", 0.5}, {"initial_trust", 0.5}}, "site", m, 1});
    for (int i = 1; i <= 3; ++i) {
      const std::string site = base + "/sites/" + std::to_string(i);
      flow.push_back({site + "/choice", {{"action", action_at(m, i)}}, "trust", m, i});
      flow.push_back({site + "/trust",
                      {{"trust_report", report_at(m, i)}},
                      i < 3 ? "site" : "questionnaire",
                      m,
                      i < 3 ? i + 1 : 0});
    }
    flow.push_back(
        {base + "/questionnaire", questionnaire(), m < 3 ? "mission_start" : "debrief", m < 3 ? m + 1 : 0, 0});
  }
  flow.push_back({"/api/complete", Json::object(), "done", 0, 0});
  ASSERT_EQ(flow.size(), 28u);

  std::string at = "consent";
  int mission = 0, site = 0;
  for (std::size_t k = 0; k < flow.size(); ++k) {
    for (std::size_t j = k + 1; j < flow.size(); ++j) {
      const Reply r = s.post(flow[j].path, token, flow[j].body);
      EXPECT_EQ(r.status, 409) << "at " << at << " " << mission << "/" << site << ": " << flow[j].path << " " << r.text;
      EXPECT_EQ(r.json.value("code", ""), "out_of_order") << flow[j].path;
      EXPECT_NE(r.json.value("error", "").find("the participant is at step '" + at + "'"), std::string::npos) << r.text;
    }
    const Reply st = s.get("/api/state", token);
    EXPECT_EQ(st.json["step"], at);
    EXPECT_EQ(st.json["mission"], mission);
    EXPECT_EQ(st.json["site"], site);
    const Reply r = s.post(flow[k].path, token, flow[k].body);
    ASSERT_EQ(r.status, 200) << flow[k].path << " " << r.text;
    EXPECT_EQ(r.json["step"], flow[k].then) << flow[k].path;
    at = flow[k].then, mission = flow[k].mission, site = flow[k].site;
    // A repeated send is answered with what was stored, not refused.
    const Reply again = s.post(flow[k].path, token, flow[k].body);
    EXPECT_EQ(again.status, 200) << flow[k].path << " " << again.text;
    EXPECT_TRUE(again.json.value("repeated", false)) << flow[k].path;
  }
  const Reply done = s.get("/api/state", token);
  EXPECT_EQ(done.json["step"], "done");
  // The pages get the step names (in protocol order) and the slider's step from the server.
  std::vector<std::string> names;
  for (const auto& step : done.json["steps"]) names.push_back(step["step"]);
  EXPECT_EQ(names, (std::vector<std::string>{"consent", "declined", "demographics", "instructions", "mission_start",
                                             "site", "trust", "questionnaire", "debrief", "done"}));
  EXPECT_EQ(done.json["steps"][1]["phase"], "out");
  EXPECT_TRUE(done.json["steps"][9]["final"].get<bool>());
  EXPECT_EQ(done.json["config"]["trust_slider_step"], 0.05);
  EXPECT_EQ(s.get("/api/admin/participants", kAdmin).json["steps"], done.json["steps"]);

  const std::string declining = enroll(s)["token"];
  const Reply no = s.post("/api/consent", declining, {{"accept", false}});
  ASSERT_EQ(no.status, 200);
  EXPECT_EQ(no.json["step"], "declined");
  for (std::size_t j = 1; j < flow.size(); ++j) {
    const Reply r = s.post(flow[j].path, declining, flow[j].body);
    EXPECT_EQ(r.status, 409) << flow[j].path << " " << r.text;
    EXPECT_EQ(r.json.value("code", ""), "out_of_order") << flow[j].path;
  }
  EXPECT_EQ(s.get("/api/state", declining).json["step"], "declined");
  const Reply changed = s.post("/api/consent", declining, {{"accept", true}});
  EXPECT_EQ(changed.json["step"], "declined") << "a repeated consent is answered with the stored one";
  EXPECT_TRUE(changed.json.value("repeated", false));
}

// What the pages learn without a participant: the study's [testbed] devices (GET /api/health, asked before
// enrolment), and the admin list's N (the trust charts' x-axis ends there, however far a participant is).
TEST_P(ServerApi, HealthNamesTheAdmittedDevicesAndTheAdminListNamesN) {
  TempDir dir(GetParam());
  {
    Server s(dir);
    const Reply health = s.get("/api/health");
    ASSERT_EQ(health.status, 200);
    EXPECT_EQ(health.json["devices"], "any");
    EXPECT_EQ(s.get("/api/admin/participants", kAdmin).json["sites"], 3);
  }
  TempDir other(GetParam());
  auto desktop = short_study(5);
  desktop.testbed.devices = tava::study::Devices::desktop;
  Server s(other, desktop);
  EXPECT_EQ(s.get("/api/health").json["devices"], "desktop");
  EXPECT_EQ(s.get("/api/admin/participants", kAdmin).json["sites"], 5);
}

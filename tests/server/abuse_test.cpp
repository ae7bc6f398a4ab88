// Abuse tests: what a stranger could do to a study that is open on the internet, sent as real requests over
// loopback, and what the server does about it (docs/api.md, Security): agents only with a key the researcher
// made, caps per key on agents and sites, an enrolment rate limit per client address, the study's cap on
// participants, recruitment ids in one canonical form, resume only with the platform session id or the
// browser's token, pilot participants only through a pilot link, and the fast-answer flag.
// On both stores (…/SQLite always, …/PostgreSQL when TAVA_TEST_POSTGRES_URL is set).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "harness.hpp"

using namespace harness;

namespace {

class Abuse : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !tava::test::postgres_test_url()) {
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
    }
  }
};

const std::string kEnroll = "/api/studies/test-study/enroll";

Json agent_body(const std::string& participant = "unity-1") {
  return {{"study", "test-study"}, {"strategy", "non-learner"}, {"initial_trust", 0.5}, {"participant", participant}};
}

Reply enroll(const Server& s, const Json& recruitment, const std::string& token = "") {
  return s.post(kEnroll, token, {{"recruitment", recruitment}});
}

std::string header_of(const std::string& raw, const std::string& name) {
  std::string head = raw.substr(0, raw.find("\r\n\r\n")), lower = head, key = "\r\n" + name + ":";
  for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (auto& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto at = lower.find(key);
  if (at == std::string::npos) return "";
  const auto from = at + key.size(), to = head.find("\r\n", from);
  std::string v = head.substr(from, to == std::string::npos ? std::string::npos : to - from);
  while (!v.empty() && v.front() == ' ') v.erase(v.begin());
  return v;
}

// An enrolment as raw bytes from the source address `from` (127.0.0.x: another client).
std::string raw_enroll(const Server& s, const std::string& from, const Json& body = {{"recruitment", Json::object()}}) {
  const std::string b = body.dump();
  return raw_http(s.http->port(),
                  "POST " + kEnroll +
                      " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nConnection: close\r\n"
                      "Content-Length: " +
                      std::to_string(b.size()) + "\r\n\r\n" + b,
                  from);
}

Json questionnaire() {
  return {{"muir", {50, 60, 70, 80, 90, 40, 30, 20, 10}},
          {"reliance", {1, 2, 3, 4, 5, 6}},
          {"tlx", {{"mental", 40}, {"temporal", 30}, {"performance", 80}, {"effort", 50}, {"frustration", 20}}}};
}

// Mission m of a 3-site study, every answer at once (a script), or `pause` between the answers; each choice
// says it took `decision_ms`.
void play_mission(const Server& s, const std::string& token, int m, std::chrono::milliseconds pause = {},
                  double decision_ms = 10) {
  const std::string base = "/api/missions/" + std::to_string(m);
  ASSERT_EQ(s.post(base + "/start", token, {{"preference_health", 0.6}, {"initial_trust", 0.5}}).status, 200);
  for (int i = 1; i <= 3; ++i) {
    const std::string site = base + "/sites/" + std::to_string(i);
    std::this_thread::sleep_for(pause);
    ASSERT_EQ(s.post(site + "/choice", token, {{"action", (m + i) % 2}, {"decision_ms", decision_ms}}).status, 200);
    std::this_thread::sleep_for(pause);
    ASSERT_EQ(s.post(site + "/trust", token, {{"trust_report", 0.5}}).status, 200);
  }
  ASSERT_EQ(s.post(base + "/questionnaire", token, questionnaire()).status, 200);
}

void finish(const Server& s, const std::string& token) {
  pass_intro(s, token);
  for (int m = 1; m <= 3; ++m) play_mission(s, token, m);
  const Reply done = s.post("/api/complete", token, Json::object());
  ASSERT_EQ(done.status, 200) << done.text;
  ASSERT_EQ(done.json["redirect_url"], "https://example.org/complete?cc=TEST");
}

Json admin_participant(const Server& s, const std::string& id) {
  const Reply list = s.get("/api/admin/participants", kAdmin);
  for (const auto& p : list.json["participants"]) {
    if (p["id"] == id) return p;
  }
  return Json();
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(Backends, Abuse, ::testing::Values(Backend::sqlite, Backend::postgres),
                         [](const ::testing::TestParamInfo<Backend>& param) {
                           return tava::test::backend_name(param.param);
                         });

// ---- agents ------------------------------------------------------------------------------------------------

TEST_P(Abuse, CreatingAnAgentNeedsAnAgentKey) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string participant = enroll(s, Json::object()).json["token"];
  for (const std::string& key : {std::string(), std::string("wrong-key-0123456789abcdef"), participant, kAdmin,
                                 kAgentKey.substr(0, kAgentKey.size() - 1), kAgentKey + "x"}) {
    const Reply r = s.post("/api/agent/sessions", key, agent_body());
    EXPECT_EQ(r.status, 401) << "key '" << key << "': " << r.text;
    EXPECT_EQ(r.json.value("code", ""), "unauthorized");
  }
  // Unauthenticated, even a body the key would be refused for is not looked at.
  EXPECT_EQ(s.post("/api/agent/sessions", "", {{"sites", 10000}}).status, 401);
  EXPECT_EQ(s.get("/api/admin/agent-keys", kAdmin).json["keys"][0]["agents"], 0) << "nothing was stored";

  const Reply made = s.post("/api/agent/sessions", kAgentKey, agent_body());
  ASSERT_EQ(made.status, 201) << made.text;
  // The agent's own token, not the key, drives it.
  const std::string base = "/api/agent/sessions/" + made.json["agent_id"].get<std::string>();
  EXPECT_EQ(s.post(base + "/recommend", kAgentKey, {{"site", 1}, {"after_scan", 0.4}}).status, 403);
  EXPECT_EQ(s.post(base + "/recommend", made.json["token"], {{"site", 1}, {"after_scan", 0.4}}).status, 200);
}

TEST_P(Abuse, AgentKeysOfTheAdminPageAreShownOnceStoredHashedAndRevocable) {
  TempDir dir(GetParam());
  Server s(dir);
  EXPECT_EQ(s.post("/api/admin/agent-keys", "", {{"label", "x"}}).status, 401);
  const Reply made = s.post("/api/admin/agent-keys", kAdmin, {{"label", "unity lab"}});
  ASSERT_EQ(made.status, 201) << made.text;
  const std::string key = made.json["key"], id = made.json["id"];
  EXPECT_GE(key.size(), 32u);
  EXPECT_EQ(made.json["max_agents"], 1000);
  EXPECT_EQ(made.json["max_sites"], 3) << "the study's N";

  const Reply agent = s.post("/api/agent/sessions", key, agent_body());
  ASSERT_EQ(agent.status, 201) << agent.text;
  EXPECT_EQ(s.store->agent(agent.json["agent_id"])->credential, id) << "the agent records the key that made it";

  const Reply list = s.get("/api/admin/agent-keys", kAdmin);
  ASSERT_EQ(list.status, 200);
  EXPECT_EQ(list.text.find(key), std::string::npos) << "the list never holds a key";
  EXPECT_EQ(list.text.find(kAgentKey), std::string::npos);
  bool listed = false;
  for (const auto& k : list.json["keys"]) {
    if (k["id"] != id) continue;
    listed = true;
    EXPECT_EQ(k["label"], "unity lab");
    EXPECT_EQ(k["agents"], 1);
    EXPECT_TRUE(k["revoked"].is_null());
  }
  EXPECT_TRUE(listed) << list.text;
  for (const auto& c : s.store->credentials("test-study", "agent_key")) {
    EXPECT_EQ(c.hash.size(), 64u);
    EXPECT_EQ(c.hash, tava::server::sha256_hex(c.origin == "admin" ? key : kAgentKey)) << "stored as SHA-256";
  }

  EXPECT_EQ(s.post("/api/admin/agent-keys/" + id + "/revoke", kAdmin, Json::object()).status, 200);
  const Reply refused = s.post("/api/agent/sessions", key, agent_body());
  EXPECT_EQ(refused.status, 401) << refused.text;
  EXPECT_NE(refused.json.value("error", "").find("revoked"), std::string::npos) << refused.text;
  // What it made keeps working with its own token.
  const std::string base = "/api/agent/sessions/" + agent.json["agent_id"].get<std::string>();
  EXPECT_EQ(s.get(base, agent.json["token"]).status, 200);
  EXPECT_EQ(s.post("/api/admin/agent-keys/k-unknown/revoke", kAdmin, Json::object()).status, 404);
  // A key given to tava serve can be revoked too, and stays so after a restart.
  std::string cli;
  const Reply keys = s.get("/api/admin/agent-keys", kAdmin);
  for (const auto& k : keys.json["keys"]) {
    if (k["origin"] == "command_line") cli = k["id"];
  }
  ASSERT_FALSE(cli.empty());
  EXPECT_EQ(s.post("/api/admin/agent-keys/" + cli + "/revoke", kAdmin, Json::object()).status, 200);
  EXPECT_EQ(s.post("/api/agent/sessions", kAgentKey, agent_body()).status, 401);
}

TEST_P(Abuse, AKeyMakesAtMostItsCapOfAgents) {
  TempDir dir(GetParam());
  Server s(dir, short_study(), [](tava::server::ServiceOptions& o) { o.agent_max_agents = 2; });
  const Reply made = s.post("/api/admin/agent-keys", kAdmin, {{"label", "small"}, {"max_agents", 3}});
  ASSERT_EQ(made.status, 201) << made.text;
  const std::string key = made.json["key"];
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(s.post("/api/agent/sessions", key, agent_body("u" + std::to_string(i))).status, 201);
  const Reply over = s.post("/api/agent/sessions", key, agent_body("u4"));
  EXPECT_EQ(over.status, 403) << over.text;
  EXPECT_EQ(over.json.value("code", ""), "limit_reached");
  EXPECT_NE(over.json.value("error", "").find("3 agents"), std::string::npos) << over.text;
  // The --agent-key key has its own cap (--agent-max-agents 2 here), counted apart.
  EXPECT_EQ(s.post("/api/agent/sessions", kAgentKey, agent_body("c1")).status, 201);
  EXPECT_EQ(s.post("/api/agent/sessions", kAgentKey, agent_body("c2")).status, 201);
  EXPECT_EQ(s.post("/api/agent/sessions", kAgentKey, agent_body("c3")).status, 403);
  // The cap holds after a restart (it counts the stored agents).
  Server again(dir, short_study(), [](tava::server::ServiceOptions& o) { o.agent_max_agents = 2; });
  EXPECT_EQ(again.post("/api/agent/sessions", key, agent_body("u5")).status, 403);
  EXPECT_EQ(again.post("/api/agent/sessions", kAgentKey, agent_body("c4")).status, 403);
}

TEST_P(Abuse, AnAgentHasAtMostTheSitesOfItsKey) {
  TempDir dir(GetParam());
  Server s(dir);
  // 10,000 prior threats (the attack: a big agent per request): refused, naming the cap (the study's N = 3).
  Json big = agent_body();
  big["prior_threats"] = std::vector<double>(10000, 0.5);
  const Reply r = s.post("/api/agent/sessions", kAgentKey, big);
  EXPECT_EQ(r.status, 400) << r.text.substr(0, 300);
  EXPECT_NE(r.json.value("error", "").find("prior_threats"), std::string::npos) << r.text.substr(0, 300);
  EXPECT_NE(r.json.value("error", "").find("1 to 3 sites"), std::string::npos) << r.text.substr(0, 300);
  Json four = agent_body();
  four["sites"] = 4;
  const Reply r4 = s.post("/api/agent/sessions", kAgentKey, four);
  EXPECT_EQ(r4.status, 400);
  EXPECT_NE(r4.json.value("error", "").find("sites: 4"), std::string::npos) << r4.text;
  four["sites"] = 3;
  EXPECT_EQ(s.post("/api/agent/sessions", kAgentKey, four).status, 201);
  // A key with its own cap.
  const std::string key =
      s.post("/api/admin/agent-keys", kAdmin, {{"label", "long runs"}, {"max_sites", 5}}).json["key"];
  Json five = agent_body();
  five["prior_threats"] = std::vector<double>(5, 0.5);
  EXPECT_EQ(s.post("/api/agent/sessions", key, five).status, 201);
  five["prior_threats"] = std::vector<double>(6, 0.5);
  EXPECT_EQ(s.post("/api/agent/sessions", key, five).status, 400);
  EXPECT_EQ(s.get("/api/admin/agent-keys", kAdmin).json["keys"][0]["agents"], 1) << "refused agents are not stored";
}

// ---- enrolment ---------------------------------------------------------------------------------------------

TEST_P(Abuse, AnEnrolmentFloodFromOneAddressIsRateLimitedAndOthersStillEnrol) {
  TempDir dir(GetParam());
  // The defaults of tava serve: 30 per minute per address, bursts of 30.
  Server s(dir, short_study(), [](tava::server::ServiceOptions& o) {
    o.enroll_per_minute = 30;
    o.enroll_burst = 30;
  });
  const auto t0 = std::chrono::steady_clock::now();
  int accepted = 0;
  std::string refused;
  for (int i = 0; i < 60 && refused.empty(); ++i) {
    const std::string r = raw_enroll(s, "127.0.0.1");
    if (raw_status(r) == 200)
      ++accepted;
    else
      refused = r;
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_FALSE(refused.empty()) << "60 enrolments from one address in " << elapsed << " s were all accepted";
  EXPECT_EQ(raw_status(refused), 429) << refused.substr(0, 400);
  EXPECT_GE(accepted, 30);
  EXPECT_LE(accepted, 30 + static_cast<int>(elapsed / 2.0) + 1) << "refilled at one per 2 s";
  EXPECT_NE(refused.find("\"rate_limited\""), std::string::npos) << refused.substr(0, 400);
  EXPECT_NE(refused.find("try again in"), std::string::npos) << refused.substr(0, 400);
  const std::string retry = header_of(refused, "Retry-After");
  ASSERT_FALSE(retry.empty()) << refused.substr(0, 400);
  EXPECT_GE(std::stoi(retry), 1);
  EXPECT_LE(std::stoi(retry), 2);
  // Another client (source address 127.0.0.2) still enrols, at once.
  const std::string other = raw_enroll(s, "127.0.0.2");
  EXPECT_EQ(raw_status(other), 200) << other.substr(0, 400);
  EXPECT_EQ(s.store->participants("test-study").size(), static_cast<std::size_t>(accepted + 1));
}

TEST(AbuseRateLimiter, BucketsRefillPerAddressAndIpv6CountsPerSlash64) {
  using tava::server::RateLimiter;
  RateLimiter limit(30, 3);
  const auto t = std::chrono::steady_clock::now();
  for (int i = 0; i < 3; ++i) EXPECT_EQ(limit.take("10.0.0.1", t), 0);
  EXPECT_EQ(limit.take("10.0.0.1", t), 2);
  EXPECT_EQ(limit.take("10.0.0.2", t), 0);
  EXPECT_EQ(limit.take("10.0.0.1", t + std::chrono::milliseconds(2100)), 0) << "one more after 2 s";
  EXPECT_EQ(RateLimiter::client_key("2001:db8:1:2:aaaa::1"), RateLimiter::client_key("2001:db8:1:2:bbbb::7"));
  EXPECT_NE(RateLimiter::client_key("2001:db8:1:2::1"), RateLimiter::client_key("2001:db8:1:3::1"));
  EXPECT_EQ(RateLimiter::client_key("::ffff:192.0.2.7"), "192.0.2.7");
  RateLimiter off(0, 30);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(off.take("10.0.0.1", t), 0);
}

TEST_P(Abuse, AFullStudyRefusesNewParticipantsWith503) {
  TempDir dir(GetParam());
  auto study = short_study();
  study.testbed.max_participants = 3;
  Server s(dir, study);
  std::vector<std::string> tokens;
  for (int i = 0; i < 3; ++i) {
    const Reply r = enroll(s, {{"PROLIFIC_PID", "p" + std::to_string(i)}, {"SESSION_ID", "s"}});
    ASSERT_EQ(r.status, 200) << r.text;
    tokens.push_back(r.json["token"]);
  }
  const Reply full = enroll(s, {{"PROLIFIC_PID", "p3"}});
  EXPECT_EQ(full.status, 503) << full.text;
  EXPECT_EQ(full.json.value("code", ""), "study_full");
  EXPECT_NE(full.json.value("error", "").find("3 participants"), std::string::npos) << full.text;
  EXPECT_EQ(s.store->participants("test-study").size(), 3u);
  // Those enrolled resume; pilots do not count; an excluded or declining participant frees a place.
  EXPECT_EQ(enroll(s, {{"PROLIFIC_PID", "p0"}}, tokens[0]).status, 200);
  EXPECT_EQ(s.post(kEnroll, "", {{"pilot", pilot_code(s)}}).status, 200);
  ASSERT_EQ(s.post("/api/admin/participants/p00002/exclude", kAdmin, {{"excluded", true}}).status, 200);
  EXPECT_EQ(enroll(s, {{"PROLIFIC_PID", "p4"}}).status, 200);
  EXPECT_EQ(enroll(s, {{"PROLIFIC_PID", "p5"}}).status, 503);
  ASSERT_EQ(s.post("/api/consent", tokens[2], {{"accept", false}}).status, 200);
  EXPECT_EQ(enroll(s, {{"PROLIFIC_PID", "p5"}}).status, 200);
  EXPECT_EQ(enroll(s, {{"PROLIFIC_PID", "p6"}}).status, 503);
}

TEST_P(Abuse, ARecruitmentIdResumesOnlyWithItsSessionIdOrItsToken) {
  TempDir dir(GetParam());
  Server s(dir);
  const Reply victim =
      enroll(s, {{"PROLIFIC_PID", "5f1e2d0a9b8c7d6e5f4a3b2c"}, {"STUDY_ID", "st"}, {"SESSION_ID", "se55"}});
  ASSERT_EQ(victim.status, 200);
  const std::string token = victim.json["token"];
  pass_intro(s, token);
  const Reply other = enroll(s, {{"PROLIFIC_PID", "another"}});
  const std::string other_token = other.json["token"];

  // The victim's id without a session id, with another one, with another participant's token: 409, no token.
  for (const auto& [recruitment, bearer] : std::vector<std::pair<Json, std::string>>{
           {{{"PROLIFIC_PID", "5f1e2d0a9b8c7d6e5f4a3b2c"}}, ""},
           {{{"PROLIFIC_PID", "5f1e2d0a9b8c7d6e5f4a3b2c"}, {"STUDY_ID", "st"}, {"SESSION_ID", "attacker"}}, ""},
           {{{"PROLIFIC_PID", "5F1E2D0A9B8C7D6E5F4A3B2C"}, {"SESSION_ID", "se56"}}, ""},
           {{{"workerId", "5f1e2d0a9b8c7d6e5f4a3b2c"}, {"assignmentId", "se55"}}, ""},  // not the platform's session
           {{{"PROLIFIC_PID", "5f1e2d0a9b8c7d6e5f4a3b2c"}}, other_token},
           {{{"PROLIFIC_PID", "5f1e2d0a9b8c7d6e5f4a3b2c"}}, std::string(32, '0')},
       }) {
    const Reply r = enroll(s, recruitment, bearer);
    EXPECT_EQ(r.status, 409) << recruitment.dump() << " → " << r.text;
    EXPECT_EQ(r.json.value("code", ""), "already_enrolled") << r.text;
    EXPECT_FALSE(r.json.contains("token"));
    EXPECT_EQ(r.text.find(token), std::string::npos) << "the victim's token leaked";
    EXPECT_NE(r.json.value("error", "").find("browser where you started"), std::string::npos) << r.text;
  }
  // The same submission reopened (same SESSION_ID, in any case): resumed.
  const Reply same = enroll(s, {{"PROLIFIC_PID", "5f1e2d0a9b8c7d6e5f4a3b2c"}, {"SESSION_ID", "SE55"}});
  EXPECT_EQ(same.status, 200) << same.text;
  EXPECT_EQ(same.json.value("token", ""), token);
  EXPECT_TRUE(same.json.value("resumed", false));
  // The browser that holds the token (app.js sends it from localStorage): resumed without the session id.
  const Reply by_token = enroll(s, {{"PROLIFIC_PID", "5f1e2d0a9b8c7d6e5f4a3b2c"}}, token);
  EXPECT_EQ(by_token.status, 200) << by_token.text;
  EXPECT_EQ(by_token.json.value("token", ""), token);
  EXPECT_EQ(by_token.json.value("state", ""), "mission_start");
  // Enrolled without a session id: only the token resumes.
  const std::string bare = enroll(s, {{"workerId", "A1B2C3"}}).json["token"];
  EXPECT_EQ(enroll(s, {{"workerId", "A1B2C3"}}).status, 409);
  EXPECT_EQ(enroll(s, {{"workerId", "A1B2C3"}, {"assignmentId", ""}}).status, 400);
  EXPECT_EQ(enroll(s, {{"workerId", "a1b2c3"}}, bare).json.value("token", ""), bare);
  EXPECT_EQ(s.store->participants("test-study").size(), 3u);
}

TEST_P(Abuse, AFinishedRecruitmentIdCannotEnrolAgainInAnyForm) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string id = "5f1e2d0a9b8c7d6e5f4a3b2c";
  const Reply first = enroll(s, {{"PROLIFIC_PID", id}, {"SESSION_ID", "se1"}});
  ASSERT_EQ(first.status, 200);
  finish(s, first.json["token"]);
  const std::string zwsp = "\xE2\x80\x8B", nbsp = "\xC2\xA0", bom = "\xEF\xBB\xBF";
  std::string upper = id;
  for (auto& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const std::vector<Json> variants{
      {{"PROLIFIC_PID", upper}},
      {{"PROLIFIC_PID", "  " + id + " "}},
      {{"PROLIFIC_PID", zwsp + id}},
      {{"PROLIFIC_PID", id + zwsp}},
      {{"PROLIFIC_PID", nbsp + upper + bom}},
      {{"workerId", id}},
      {{"workerId", upper}, {"assignmentId", "se1"}},
      {{"PROLIFIC_PID", id}, {"SESSION_ID", "se1"}},
  };
  for (const auto& v : variants) {
    const Reply r = enroll(s, v);
    EXPECT_EQ(r.status, 409) << v.dump() << " → " << r.text;
    EXPECT_EQ(r.json.value("code", ""), "already_completed") << r.text;
    EXPECT_EQ(r.text.find("example.org/complete"), std::string::npos) << "the completion URL again";
    EXPECT_FALSE(r.json.contains("token"));
  }
  // Invisible or non-ASCII characters inside an id: refused, naming the field and the character.
  const Reply inside = enroll(s, {{"PROLIFIC_PID", "5f1e" + zwsp + "2d0a9b8c7d6e5f4a3b2c"}});
  EXPECT_EQ(inside.status, 400) << inside.text;
  EXPECT_NE(inside.json.value("error", "").find("recruitment.PROLIFIC_PID"), std::string::npos) << inside.text;
  EXPECT_NE(inside.json.value("error", "").find("U+200B"), std::string::npos) << inside.text;
  const Reply cyrillic = enroll(s, {{"workerId",
                                     "A\xD0\x92"
                                     "C"}});  // a Cyrillic В among Latin letters
  EXPECT_EQ(cyrillic.status, 400) << cyrillic.text;
  EXPECT_EQ(enroll(s, {{"PROLIFIC_PID", "  " + zwsp}}).status, 400) << "empty once trimmed";
  EXPECT_EQ(s.store->participants("test-study").size(), 1u) << "never a new participant";
  // Stored canonically: the key is the case-folded id, the Prolific id lower case, a worker id upper case.
  const auto p = s.store->participant("p00001");
  EXPECT_EQ(p->recruitment_key, id);
  const Reply worker = enroll(s, {{"workerId", " a1b2c3d4 "}});
  ASSERT_EQ(worker.status, 200);
  EXPECT_EQ(Json::parse(s.store->participant("p00002")->recruitment)["workerId"], "A1B2C3D4");
  EXPECT_EQ(s.store->participant("p00002")->recruitment_key, "a1b2c3d4");
}

TEST_P(Abuse, PilotParticipantsOnlyThroughAPilotLinkOfTheAdminPage) {
  TempDir dir(GetParam());
  Server s(dir);
  const Reply self = s.post(kEnroll, "", {{"pilot", true}});
  EXPECT_EQ(self.status, 400) << self.text;
  EXPECT_NE(self.json.value("error", "").find("pilot link"), std::string::npos) << self.text;
  EXPECT_EQ(s.post(kEnroll, "", {{"pilot", "1"}}).status, 403);
  EXPECT_EQ(s.post(kEnroll, "", {{"pilot", std::string(32, 'a')}}).status, 403);
  EXPECT_EQ(s.post(kEnroll, "", {{"pilot", 1}}).status, 400);
  EXPECT_TRUE(s.store->participants("test-study").empty()) << "nothing enrolled";
  EXPECT_EQ(s.post(kEnroll, "", {{"pilot", false}}).status, 200) << "false: an ordinary participant";

  EXPECT_EQ(s.post("/api/admin/pilot-links", "", {{"label", "lab"}}).status, 401);
  const Reply link = s.post("/api/admin/pilot-links", kAdmin, {{"label", "lab run"}});
  ASSERT_EQ(link.status, 201) << link.text;
  const std::string code = link.json["code"];
  EXPECT_EQ(link.json["link"], "/s/test-study?pilot=" + code);
  const Reply pilot = s.post(kEnroll, "", {{"pilot", code}});
  ASSERT_EQ(pilot.status, 200) << pilot.text;
  const std::string token = pilot.json["token"];
  EXPECT_TRUE(s.get("/api/state", token).json["pilot"].get<bool>());
  pass_intro(s, token);
  play_mission(s, token, 1);
  // Kept out of the main exports, in the pilot ones.
  for (const char* file : {"missions.csv", "trials.csv", "questionnaires.csv", "participants.csv"}) {
    EXPECT_EQ(s.csv(file).find(pilot.json["participant"].get<std::string>()), std::string::npos) << file;
    EXPECT_NE(s.csv(file, true).find(pilot.json["participant"].get<std::string>()), std::string::npos) << file;
  }
  const Reply links = s.get("/api/admin/pilot-links", kAdmin);
  EXPECT_EQ(links.text.find(code), std::string::npos) << "the list never holds a code";
  EXPECT_EQ(links.json["links"][0]["participants"], 1);
  EXPECT_EQ(links.json["links"][0]["label"], "lab run");
  ASSERT_EQ(
      s.post("/api/admin/pilot-links/" + link.json["id"].get<std::string>() + "/revoke", kAdmin, Json::object()).status,
      200);
  const Reply revoked = s.post(kEnroll, "", {{"pilot", code}});
  EXPECT_EQ(revoked.status, 403);
  EXPECT_NE(revoked.json.value("error", "").find("revoked"), std::string::npos) << revoked.text;
  // A study that is all pilot stays so, without a link.
  TempDir pilot_dir(GetParam());
  auto all = short_study();
  all.testbed.pilot = true;
  Server p(pilot_dir, all);
  const std::string t = p.post(kEnroll, "", Json::object()).json["token"];
  EXPECT_TRUE(p.get("/api/state", t).json["pilot"].get<bool>());
}

// ---- data quality ------------------------------------------------------------------------------------------

// flag_fast: the median decision time of the choices (decision_ms, as the page measured it) below the study's
// fast_answer_ms. The gap between stored answers is reported beside it (median_answer_gap_ms) but flags nothing:
// the page's own waits keep it long whatever the participant does.
TEST_P(Abuse, ParticipantsAnsweringFasterThanTheThresholdAreFlagged) {
  const auto run = [&](int threshold_ms, double decision_ms) {
    TempDir dir(GetParam());
    auto study = short_study();
    study.testbed.fast_answer_ms = threshold_ms;
    Server s(dir, study);
    const Reply e = enroll(s, {{"PROLIFIC_PID", "scripted"}});
    const std::string token = e.json["token"];
    pass_intro(s, token);
    EXPECT_FALSE(admin_participant(s, "p00001")["flag_fast"].get<bool>()) << "no answers yet: not judged";
    play_mission(s, token, 1, {}, decision_ms);
    play_mission(s, token, 2, {}, decision_ms);  // 6 choices: enough to judge (5)
    const Json p = admin_participant(s, "p00001");
    const std::string csv = s.csv("participants.csv");
    const std::string header = csv.substr(0, csv.find('\n'));
    const std::string flags =
        ",flag_fast,hidden_s,reloads,flag_hidden,median_decision_ms,median_answer_gap_ms,tab_conflicts,study_version";
    EXPECT_EQ(header.substr(header.size() - flags.size()), flags) << header;
    EXPECT_NE(csv.find("test-study,p00001,human,prolific,0,0,"), std::string::npos) << csv;
    return std::make_pair(p, csv);
  };
  // A script choosing 44 ms after each prompt: flagged (the answers stored in a burst say the same).
  const auto [fast, fast_csv] = run(500, 44);
  EXPECT_TRUE(fast["flag_fast"].get<bool>()) << fast.dump();
  EXPECT_EQ(fast["median_decision_ms"], 44.0);
  EXPECT_LT(fast["median_answer_gap_ms"].get<double>(), 500.0);
  EXPECT_NE(fast_csv.find(",1,0,0,0,44,"), std::string::npos)
      << fast_csv << " (flag_fast, hidden_s, reloads, flag_hidden, median_decision_ms)";
  // Decisions of 900 ms are not flagged, however short the gaps between the stored answers; nor with the flag
  // off (0).
  const auto [slow, slow_csv] = run(500, 900);
  EXPECT_FALSE(slow["flag_fast"].get<bool>()) << slow.dump();
  EXPECT_LT(slow["median_answer_gap_ms"].get<double>(), 500.0);
  EXPECT_NE(slow_csv.find(",0,0,0,0,900,"), std::string::npos) << slow_csv;
  const auto [off, off_csv] = run(0, 44);
  EXPECT_FALSE(off["flag_fast"].get<bool>()) << off.dump();
}

TEST_P(Abuse, ParticipantsCsvHasOneRowPerParticipantWithItsCompletion) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string done = enroll(s, {{"workerId", "W1"}}).json["token"];
  finish(s, done);
  enroll(s, Json::object());
  ASSERT_EQ(s.post("/api/admin/participants/p00002/exclude", kAdmin, {{"excluded", true}}).status, 200);
  const Reply csv = s.get("/api/admin/export/participants.csv", kAdmin);
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.content_type.rfind("text/csv", 0), 0u) << csv.content_type;
  std::vector<std::vector<std::string>> rows;
  for (std::size_t at = 0, next; at < csv.text.size(); at = next + 1) {
    next = csv.text.find('\n', at);
    std::vector<std::string> cells;
    const std::string line = csv.text.substr(at, next - at);
    for (std::size_t a = 0, b; a <= line.size(); a = b + 1) {
      b = line.find(',', a);
      if (b == std::string::npos) b = line.size();
      cells.push_back(line.substr(a, b - a));
    }
    rows.push_back(cells);
  }
  ASSERT_EQ(rows.size(), 3u) << csv.text;
  for (const auto& r : rows) ASSERT_EQ(r.size(), rows[0].size()) << csv.text;
  const auto col = [&](const std::string& name) {
    const auto it = std::find(rows[0].begin(), rows[0].end(), name);
    EXPECT_NE(it, rows[0].end()) << name;
    return static_cast<std::size_t>(it - rows[0].begin());
  };
  EXPECT_EQ(rows[0][6], "status");
  EXPECT_EQ(rows[0][8], "completed_at");
  // The pre-experiment answers and their scores (docs/questionnaires.md), between the viewport and the flags:
  // harness::demographics() answers e1..e4 = 1, 5, 1, 5 (e2, e4 reverse-keyed: 6 − x), n1..n4 = 4, 2, 4, 2.
  EXPECT_EQ(rows[0][12], "demographics_age");
  EXPECT_EQ(rows[1][col("demographics_age")], "23");
  EXPECT_EQ(rows[1][col("demographics_gender")], "Woman");
  EXPECT_EQ(rows[1][col("ipip_e2")], "5");
  EXPECT_EQ(rows[1][col("ipip_extraversion")], "1");
  EXPECT_EQ(rows[1][col("ipip_neuroticism")], "4");
  EXPECT_EQ(rows[1][col("propensity_score")], "3.5");  // (4 + (6 − 2) + 4 + 3 + 4 + 2) / 6, p2 reverse-keyed
  const auto p1 = s.store->participant("p00001");
  EXPECT_EQ(
      (std::vector<std::string>(rows[1].begin(), rows[1].begin() + 8)),
      (std::vector<std::string>{"test-study", "p00001", "human", "mturk", "0", "0", "completed", p1->created_at}));
  ASSERT_TRUE(tava::server::timestamp_ms(rows[1][8]).has_value()) << rows[1][8];
  EXPECT_GE(*tava::server::timestamp_ms(rows[1][8]), *tava::server::timestamp_ms(p1->created_at));
  const std::size_t flags = col("flag_fast");
  EXPECT_EQ(flags, rows[0].size() - 8);
  EXPECT_EQ(rows[1][flags], "1") << "a script that took 10 ms per choice: flagged under the default 500 ms: "
                                 << csv.text;
  EXPECT_EQ(rows[1][col("median_decision_ms")], "10");
  EXPECT_EQ((std::vector<std::string>(rows[2].begin() + 1, rows[2].begin() + 12)),
            (std::vector<std::string>{"p00002", "human", "", "0", "1", "active",
                                      s.store->participant("p00002")->created_at, "", "", "", ""}));
  EXPECT_EQ((std::vector<std::string>(rows[2].begin() + 12, rows[2].begin() + static_cast<long>(flags))),
            std::vector<std::string>(flags - 12, ""))
      << "no questionnaire answered";
  EXPECT_EQ((std::vector<std::string>(rows[2].begin() + static_cast<long>(flags), rows[2].end())),
            (std::vector<std::string>{"0", "0", "0", "0", "", "", "0", "1"}));
}

// The participant flow's integrity over loopback (issue 23; docs/api.md "Waits and tabs", docs/data.md): the
// server's clock holds every real wait (too_early, wait_ms_left, across a restart), one tab at a time
// (Tava-Tab, other_tab, take-over, tab_conflicts), and the data-quality columns (flag_fast from decision_ms,
// median_answer_gap_ms, per-site reloads / wait_interrupted / hidden_ms). On both stores. The waits here are
// short (a few hundred ms): only these tests wait.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "csv_rows.hpp"
#include "harness.hpp"

using namespace harness;

namespace {

class Integrity : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !tava::test::postgres_test_url()) {
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
    }
  }
};

// short_study with real waits: the robot `deploy_s` then the search `search_s`; going alone: the search only.
tava::study::Study waiting_study(double deploy_s, double search_s, int sites = 3) {
  auto s = short_study(sites);
  s.testbed.deploy_wait_s = deploy_s;
  s.testbed.search_wait_s = search_s;
  return s;
}

struct Enrolled {
  std::string token, tab, id;
};
Enrolled enroll(const Server& s) {
  const Reply r = s.post("/api/studies/test-study/enroll", "", {{"recruitment", Json::object()}});
  EXPECT_EQ(r.status, 200) << r.text;
  const std::string token = r.json.value("token", "");
  return {token, r.json.value("tab", ""), s.store->participant_by_token(token)->id};
}

void sleep_ms(long ms) {
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

using tava::test::rows_of;

std::vector<std::string> names(const std::vector<tava::store::EventRecord>& events) {
  std::vector<std::string> out;
  for (const auto& e : events) out.push_back(e.event);
  return out;
}

void start_mission(const Server& s, const std::string& token, int m = 1) {
  ASSERT_EQ(s.post("/api/missions/" + std::to_string(m) + "/start", token,
                   {{"preference_health", 0.6}, {"initial_trust", 0.5}})
                .status,
            200);
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(Backends, Integrity, ::testing::Values(Backend::sqlite, Backend::postgres),
                         [](const ::testing::TestParamInfo<Backend>& param) {
                           return tava::test::backend_name(param.param);
                         });

// The choice's reply says how long the wait is; a trust report before it has elapsed is refused with the ms
// left and stores nothing — also after a server restart and after a reload; then it is taken.
TEST_P(Integrity, NoReportBeforeTheServersWaitHasElapsed) {
  TempDir dir(GetParam());
  const auto study = waiting_study(0.6, 0.2);  // robot: 800 ms, alone: 200 ms
  auto s = std::make_unique<Server>(dir, study);
  const Enrolled p = enroll(*s);
  pass_intro(*s, p.token);
  start_mission(*s, p.token);
  const auto t0 = std::chrono::steady_clock::now();
  const Reply chose = s->post("/api/missions/1/sites/1/choice", p.token, {{"action", 1}, {"decision_ms", 900}});
  ASSERT_EQ(chose.status, 200) << chose.text;
  EXPECT_EQ(chose.json["wait_ms"], 800);
  EXPECT_GT(chose.json["wait_ms_left"].get<long>(), 0);
  EXPECT_LE(chose.json["wait_ms_left"].get<long>(), 800);

  Reply early = s->post("/api/missions/1/sites/1/trust", p.token, {{"trust_report", 0.7}});
  EXPECT_EQ(early.status, 409) << early.text;
  EXPECT_EQ(early.json["code"], "too_early");
  EXPECT_GT(early.json["ms_left"].get<long>(), 0);
  EXPECT_LE(early.json["ms_left"].get<long>(), 800);
  EXPECT_FALSE(s->store->trials(p.id).at(0).trust_report.has_value()) << "nothing stored";
  EXPECT_EQ(s->store->participant(p.id)->progress.step, "trust");

  // A restart keeps the wait: it is the stored choice's, by the server's clock.
  s.reset();
  s = std::make_unique<Server>(dir, study);
  early = s->post("/api/missions/1/sites/1/trust", p.token, {{"trust_report", 0.7}});
  EXPECT_EQ(early.json["code"], "too_early") << early.text;
  // A reloaded page is told the rest of the wait (and given its tab).
  const Reply st = s->get("/api/state?resume=1", p.token);
  ASSERT_EQ(st.status, 200);
  const long left = st.json["current"]["wait_ms_left"].get<long>();
  EXPECT_GT(left, 0);
  EXPECT_LE(left, 800);
  EXPECT_EQ(st.json["current"]["action"], 1);
  EXPECT_FALSE(st.json.value("tab", "").empty());
  const Reply again = s->post("/api/missions/1/sites/1/choice", p.token, {{"action", 0}});
  EXPECT_EQ(again.json["repeated"], true);
  EXPECT_EQ(again.json["action"], 1) << "the stored choice, not the repeat's";
  EXPECT_LE(again.json["wait_ms_left"].get<long>(), left);

  sleep_ms(left + 20);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(800));
  const Reply later = s->post("/api/missions/1/sites/1/trust", p.token, {{"trust_report", 0.7}});
  ASSERT_EQ(later.status, 200) << later.text;
  EXPECT_EQ(*s->store->trials(p.id).at(0).trust_report, 0.7);

  // Going alone waits the search only; the state after the wait says 0 left.
  const Reply alone = s->post("/api/missions/1/sites/2/choice", p.token, {{"action", 0}, {"decision_ms", 900}});
  EXPECT_EQ(alone.json["wait_ms"], 200);
  sleep_ms(220);
  EXPECT_EQ(s->get("/api/state", p.token).json["current"]["wait_ms_left"], 0);
  EXPECT_EQ(s->post("/api/missions/1/sites/2/trust", p.token, {{"trust_report", 0.6}}).status, 200);
}

// Without waits (0 s) nothing is refused and the reply says 0.
TEST_P(Integrity, AStudyWithoutWaitsTakesTheReportAtOnce) {
  TempDir dir(GetParam());
  Server s(dir, waiting_study(0, 0));
  const Enrolled p = enroll(s);
  pass_intro(s, p.token);
  start_mission(s, p.token);
  const Reply chose = s.post("/api/missions/1/sites/1/choice", p.token, {{"action", 1}});
  EXPECT_EQ(chose.json["wait_ms"], 0);
  EXPECT_EQ(chose.json["wait_ms_left"], 0);
  EXPECT_EQ(s.post("/api/missions/1/sites/1/trust", p.token, {{"trust_report", 0.5}}).status, 200);
}

// Every page load gets a new tab id; an answer from an older one is refused (409 other_tab, nothing stored, one
// more tab conflict); the older tab can take over, and then the other is refused. Events: tab_opened (each
// load that resumed the participant) and tab_taken_over; no reload events.
TEST_P(Integrity, OneTabAtATime) {
  TempDir dir(GetParam());
  Server s(dir);
  const Enrolled p = enroll(s);
  ASSERT_FALSE(p.tab.empty());
  const Reply b = s.get("/api/state?resume=1", p.token);  // tab B: a second tab (or a reload)
  const std::string tab_b = b.json.value("tab", "");
  ASSERT_FALSE(tab_b.empty());
  EXPECT_NE(tab_b, p.tab);
  EXPECT_FALSE(s.get("/api/state", p.token).json.contains("tab")) << "a state call without ?resume=1 gives none";

  const Reply refused = s.post("/api/consent", p.token, {{"accept", false}}, p.tab);
  EXPECT_EQ(refused.status, 409) << refused.text;
  EXPECT_EQ(refused.json["code"], "other_tab");
  EXPECT_FALSE(s.store->answer(p.id, "consent").has_value()) << "nothing stored";
  EXPECT_EQ(s.store->participant(p.id)->progress.step, "consent");
  ASSERT_EQ(s.post("/api/consent", p.token, {{"accept", true}}, tab_b).status, 200);

  // Tab A takes over: its new id is the newest, tab B's answers are refused from now on.
  const Reply taken = s.get("/api/state?resume=1&take_over=1", p.token);
  ASSERT_EQ(taken.status, 200);
  const std::string tab_c = taken.json.value("tab", "");
  EXPECT_EQ(s.post("/api/demographics", p.token, demographics(), tab_b).json["code"], "other_tab");
  EXPECT_FALSE(s.store->answer(p.id, "demographics").has_value());
  ASSERT_EQ(s.post("/api/demographics", p.token, demographics(), tab_c).status, 200);
  // Every answer is checked, a site's choice and report too.
  ASSERT_EQ(s.post("/api/instructions", p.token, {{"comprehension", comprehension_answers()}}, tab_c).status, 200);
  ASSERT_EQ(
      s.post("/api/missions/1/start", p.token, {{"preference_health", 0.6}, {"initial_trust", 0.5}}, tab_c).status,
      200);
  EXPECT_EQ(s.post("/api/missions/1/sites/1/choice", p.token, {{"action", 0}}, tab_b).json["code"], "other_tab");
  EXPECT_TRUE(s.store->trials(p.id).empty());
  ASSERT_EQ(s.post("/api/missions/1/sites/1/choice", p.token, {{"action", 1}}, tab_c).status, 200);
  EXPECT_EQ(s.post("/api/missions/1/sites/1/trust", p.token, {{"trust_report", 0.2}}, tab_b).json["code"], "other_tab");
  EXPECT_FALSE(s.store->trials(p.id).at(0).trust_report.has_value());
  ASSERT_EQ(s.post("/api/missions/1/sites/1/trust", p.token, {{"trust_report", 0.8}}, tab_c).status, 200);

  // A malformed header is bad input, not another tab.
  const Reply bad = s.post("/api/missions/1/sites/2/choice", p.token, {{"action", 0}}, "not a tab!");
  EXPECT_EQ(bad.status, 400);
  EXPECT_NE(bad.json.value("error", "").find("Tava-Tab"), std::string::npos) << bad.text;
  EXPECT_EQ(s.get("/api/state?take_over=1", p.token).status, 400) << "take_over only with resume=1";

  std::vector<std::string> tabs;
  for (const auto& e : s.store->events(p.id)) {
    if (e.event.rfind("tab_", 0) == 0 || e.event == "reload") tabs.push_back(e.event);
  }
  EXPECT_EQ(tabs, (std::vector<std::string>{"tab_opened", "tab_taken_over"}))
      << "the enrolment (a new participant's first load) stores no tab event";
  const auto rows = rows_of(s.csv("participants.csv"));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("tab_conflicts"), "4");
  EXPECT_EQ(rows[0].at("reloads"), "1") << "the second tab's load";
  EXPECT_EQ(s.get("/api/admin/participants", kAdmin).json["participants"][0]["tab_conflicts"], 4);
}

// flag_fast from the median decision_ms (below [testbed] fast_answer_ms), the answer gap as its own column; per
// site: reloads, wait_interrupted and hidden_ms.
TEST_P(Integrity, FlagsAndPerSiteColumnsComeFromTheChoicesAndTheEvents) {
  TempDir dir(GetParam());
  auto study = waiting_study(0.3, 0, 5);  // robot: 300 ms, alone: none
  study.testbed.fast_answer_ms = 500;
  Server s(dir, study);
  const Enrolled fast = enroll(s), slow = enroll(s);
  for (const auto* p : {&fast, &slow}) {
    pass_intro(s, p->token);
    start_mission(s, p->token);
    for (int i = 1; i <= 5; ++i) {
      const std::string site = "/api/missions/1/sites/" + std::to_string(i);
      const double ms = p == &fast ? 40.0 + 10 * i : 2000.0 + i;
      const int action = p == &slow && i == 2 ? 1 : 0;
      ASSERT_EQ(s.get(site, p->token).status, 200);
      if (p == &slow && i == 3) {
        ASSERT_EQ(s.get("/api/state?resume=1", p->token).status, 200);  // before choosing
      }
      ASSERT_EQ(s.post(site + "/choice", p->token, {{"action", action}, {"decision_ms", ms}}).status, 200);
      if (p == &slow && i == 2) {
        // a reload during the robot's wait, and the page hidden for 700 ms during the site
        ASSERT_EQ(s.get("/api/state?resume=1", p->token).status, 200);
        const Json visible = {
            {"event", "visible"}, {"client_ms", 100}, {"mission", 1}, {"site", 2}, {"detail", {{"hidden_ms", 700}}}};
        ASSERT_EQ(s.post("/api/events", p->token, {{"events", {visible}}}).status, 200);
        sleep_ms(320);
      }
      ASSERT_EQ(s.post(site + "/trust", p->token, {{"trust_report", 0.5}}).status, 200);
    }
  }
  const auto participants = rows_of(s.csv("participants.csv"));
  ASSERT_EQ(participants.size(), 2u);
  EXPECT_EQ(participants[0].at("flag_fast"), "1");
  EXPECT_EQ(participants[0].at("median_decision_ms"), "70");
  EXPECT_FALSE(participants[0].at("median_answer_gap_ms").empty());
  EXPECT_EQ(participants[1].at("flag_fast"), "0");
  EXPECT_EQ(participants[1].at("median_decision_ms"), "2003");
  EXPECT_EQ(participants[1].at("reloads"), "2");
  EXPECT_EQ(participants[1].at("tab_conflicts"), "0");

  std::map<int, std::map<std::string, std::string>> slow_sites;
  for (const auto& row : rows_of(s.csv("trials.csv"))) {
    if (row.at("participant") == slow.id) slow_sites[std::stoi(row.at("site"))] = row;
  }
  ASSERT_EQ(slow_sites.size(), 5u);
  EXPECT_EQ(slow_sites[1].at("reloads"), "0");
  EXPECT_EQ(slow_sites[1].at("wait_interrupted"), "0");
  EXPECT_EQ(slow_sites[1].at("hidden_ms"), "0");
  EXPECT_EQ(slow_sites[2].at("reloads"), "1");
  EXPECT_EQ(slow_sites[2].at("wait_interrupted"), "1");
  EXPECT_EQ(slow_sites[2].at("hidden_ms"), "700");
  EXPECT_EQ(slow_sites[2].at("decision_ms"), "2002");
  EXPECT_EQ(slow_sites[3].at("reloads"), "1");
  EXPECT_EQ(slow_sites[3].at("wait_interrupted"), "0") << "a load before the choice interrupts no wait";

  const Reply list = s.get("/api/admin/participants", kAdmin);
  EXPECT_EQ(list.json["participants"][0]["flag_fast"], true);
  EXPECT_EQ(list.json["participants"][0]["median_decision_ms"], 70.0);
  EXPECT_EQ(list.json["participants"][1]["flag_fast"], false);
  // The enrolment and the reloads are tab events; no reload event any more.
  const auto events = names(s.store->events(slow.id));
  EXPECT_EQ(std::count(events.begin(), events.end(), "tab_opened"), 2);
  EXPECT_EQ(std::count(events.begin(), events.end(), "reload"), 0);
}

// At the questionnaire step the state gives the mission just finished as stored (issue 23, point 6: the page's
// mission-end summary): missions.csv's end_health, time_used_s and performance, and the sites with a threat as
// trials.csv has them; none before the last report, none once the next mission begins.
TEST_P(Integrity, TheStateAfterAMissionGivesItsStoredEnd) {
  TempDir dir(GetParam());
  Server s(dir, waiting_study(0, 0, 4));
  const Enrolled p = enroll(s);
  pass_intro(s, p.token);
  start_mission(s, p.token);
  for (int i = 1; i <= 4; ++i) {
    const std::string site = "/api/missions/1/sites/" + std::to_string(i);
    ASSERT_EQ(s.post(site + "/choice", p.token, {{"action", i % 2}, {"decision_ms", 1500}}).status, 200);
    EXPECT_FALSE(s.get("/api/state", p.token).json["current"].contains("mission_end")) << "site " << i;
    ASSERT_EQ(s.post(site + "/trust", p.token, {{"trust_report", 0.5}}).status, 200);
  }
  const Reply st = s.get("/api/state", p.token);
  ASSERT_EQ(st.json["step"], "questionnaire") << st.text;
  const Json end = st.json["current"]["mission_end"];
  ASSERT_TRUE(end.is_object()) << st.text;
  const auto missions = rows_of(s.csv("missions.csv"));
  ASSERT_EQ(missions.size(), 1u);
  EXPECT_DOUBLE_EQ(end["end"]["health"].get<double>(), std::stod(missions[0].at("end_health")));
  EXPECT_DOUBLE_EQ(end["end"]["time"].get<double>(), std::stod(missions[0].at("time_used_s")));
  EXPECT_NEAR(end["performance"].get<double>(), std::stod(missions[0].at("performance")),
              1e-6);  // the CSV has 8 decimals
  int threats = 0;
  for (const auto& row : rows_of(s.csv("trials.csv"))) threats += row.at("threat") == "1" ? 1 : 0;
  EXPECT_EQ(end["threats"], threats);
  EXPECT_EQ(end["sites"], 4);
  // health lost only where a threat met a participant going alone (action 0 at the odd sites)
  double lost = 0;
  for (const auto& row : rows_of(s.csv("trials.csv")))
    lost += row.at("threat") == "1" && row.at("action") == "0" ? 5.0 : 0.0;
  EXPECT_DOUBLE_EQ(end["end"]["health"].get<double>(), 100.0 - lost);

  ASSERT_EQ(s.post("/api/missions/1/questionnaire", p.token,
                   Json{{"muir", {50, 60, 70, 80, 90, 40, 30, 20, 10}},
                        {"reliance", {1, 2, 3, 4, 5, 6}},
                        {"tlx",
                         {{"mental", 40}, {"temporal", 30}, {"performance", 80}, {"effort", 50}, {"frustration", 20}}}})
                .status,
            200);
  EXPECT_FALSE(s.get("/api/state", p.token).json["current"].contains("mission_end")) << "the next mission";
}

// Issue 25, points 4, 5 and 7 over loopback, on both stores: a silent participant is timed out (their
// Latin-square row and place freed, their requests 410 timed_out, kept across a restart, restorable), the
// completion codes reach only a participant at that end, and tava loadtest's participants (source = loadtest,
// only with the admin credential) are left out of the exports unless asked for. The server's clock is the test's
// (ServiceOptions::clock_ms): no test waits.
#include <gtest/gtest.h>

#include <atomic>

#include "csv_rows.hpp"
#include "harness.hpp"

using namespace harness;

namespace {

class Timeouts : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !tava::test::postgres_test_url()) {
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
    }
  }
};

constexpr std::int64_t kStart = 1'800'000'000'000;  // the test clock's start (ms since the Unix epoch)
constexpr std::int64_t kMinute = 60'000;

// A server whose clock is `clock` (ms since the Unix epoch).
std::unique_ptr<Server> server_at(const TempDir& dir, const tava::study::Study& study,
                                  const std::shared_ptr<std::atomic<std::int64_t>>& clock) {
  return std::make_unique<Server>(
      dir, study, [clock](tava::server::ServiceOptions& o) { o.clock_ms = [clock] { return clock->load(); }; });
}

// short_study with one place and a time-out of two minutes.
tava::study::Study one_place_study() {
  auto s = short_study();
  s.testbed.max_participants = 1;
  s.testbed.timeout_min = 2.0;
  return s;
}

struct Enrolled {
  int status = 0;
  std::string token, id, code;
  int row = -1;
};
Enrolled enroll(const Server& s, const std::string& pid) {
  const Reply r = s.post("/api/studies/test-study/enroll", "", {{"recruitment", {{"PROLIFIC_PID", pid}}}});
  Enrolled out{r.status, r.json.value("token", ""), r.json.value("participant", ""), r.json.value("code", "")};
  if (!out.id.empty()) out.row = s.store->participant(out.id)->latin_row;
  return out;
}

Json listed(const Server& s, const std::string& id) {
  const Reply list = s.get("/api/admin/participants", kAdmin);
  EXPECT_EQ(list.status, 200) << list.text;
  for (const auto& p : list.json["participants"]) {
    if (p["id"] == id) return p;
  }
  return Json();
}

// participants.csv's cell of `column` in the row of participant `id` ("" when there is none).
std::string csv_cell(const std::string& csv, const std::string& id, const std::string& column) {
  for (const auto& row : tava::test::rows_of(csv)) {
    if (row.at("participant") == id) return row.count(column) ? row.at(column) : "";
  }
  return "";
}

// The short study with a Prolific completion URL that takes the code, a completion and a screened-out code.
tava::study::Study coded_study() {
  auto study = short_study();
  study.testbed.completion_url = "https://app.prolific.com/submissions/complete?cc={completion_code}";
  study.testbed.completion_code = "C0MPLETE";
  study.testbed.screened_out_code = "SCREENED1";
  return study;
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(Backends, Timeouts, ::testing::Values(Backend::sqlite, Backend::postgres),
                         [](const ::testing::TestParamInfo<Backend>& param) {
                           return tava::test::backend_name(param.param);
                         });

// max_participants = 1: the 2nd is 503 until the 1st has been silent for timeout_min; activity keeps the place;
// then the 2nd enrols with the freed row and the 1st gets 410 timed_out on every route, shown as timed_out.
TEST_P(Timeouts, ATimeOutFreesThePlaceAndTheRowOfAOnePlaceStudy) {
  TempDir dir(GetParam());
  auto clock = std::make_shared<std::atomic<std::int64_t>>(kStart);
  auto s = server_at(dir, one_place_study(), clock);
  const Enrolled first = enroll(*s, "first-pid");
  ASSERT_EQ(first.status, 200);
  EXPECT_EQ(enroll(*s, "second-pid").status, 503);
  // Activity: each request restarts the two minutes, so 3 minutes with a request every 90 s keep the place.
  for (int i = 0; i < 2; ++i) {
    clock->fetch_add(90'000);
    ASSERT_EQ(s->get("/api/state", first.token).status, 200);
  }
  const Enrolled refused = enroll(*s, "second-pid");
  EXPECT_EQ(refused.status, 503);
  EXPECT_EQ(refused.code, "study_full");
  EXPECT_EQ(listed(*s, first.id)["status"], "active");

  clock->fetch_add(2 * kMinute + 1);  // silent for more than timeout_min
  const Enrolled second = enroll(*s, "second-pid");
  ASSERT_EQ(second.status, 200) << "the time-out freed the place";
  EXPECT_EQ(second.row, first.row) << "the freed Latin-square row is the least filled again";
  EXPECT_EQ(enroll(*s, "third-pid").status, 503) << "one place: taken by the second";

  for (const auto& [method, path] : std::vector<std::pair<std::string, std::string>>{
           {"GET", "/api/state"}, {"POST", "/api/consent"}, {"GET", "/api/missions/1/sites/1"}}) {
    const Reply r = s->call(method, path, first.token, method == "POST" ? R"({"accept":true})" : "");
    EXPECT_EQ(r.status, 410) << method << " " << path << ": " << r.text;
    EXPECT_EQ(r.json.value("code", ""), "timed_out") << r.text;
    EXPECT_NE(r.json.value("error", "").find("return your submission"), std::string::npos) << r.text;
  }
  EXPECT_FALSE(s->store->answer(first.id, "consent").has_value()) << "nothing stored after the time-out";
  // The same Prolific link (the recruitment id and its session) resumes nobody: 410 too.
  const Reply again =
      s->post("/api/studies/test-study/enroll", first.token, {{"recruitment", {{"PROLIFIC_PID", "first-pid"}}}});
  EXPECT_EQ(again.status, 410) << again.text;

  EXPECT_EQ(listed(*s, first.id)["status"], "timed_out");
  EXPECT_EQ(listed(*s, second.id)["status"], "active");
  const std::string csv = s->csv("participants.csv");
  EXPECT_EQ(csv_cell(csv, first.id, "status"), "timed_out") << csv;
  EXPECT_EQ(csv_cell(csv, second.id, "status"), "active") << csv;
}

// The admin page times out silent participants too (without an enrolment), and a time-out survives a restart
// even with the clock set back: it is stored.
TEST_P(Timeouts, ATimeOutIsStoredAndSurvivesARestart) {
  TempDir dir(GetParam());
  auto clock = std::make_shared<std::atomic<std::int64_t>>(kStart);
  std::string token, id;
  {
    auto s = server_at(dir, one_place_study(), clock);
    const Enrolled e = enroll(*s, "pid-restart");
    token = e.token, id = e.id;
    clock->fetch_add(2 * kMinute + 1);
    EXPECT_EQ(listed(*s, id)["status"], "timed_out") << "the admin list times out the silent";
    EXPECT_TRUE(s->store->participant(id)->timed_out_ms.has_value());
  }
  clock->store(kStart);  // back before the time-out: the stored time-out holds
  auto s = server_at(dir, one_place_study(), clock);
  EXPECT_EQ(s->get("/api/state", token).status, 410);
  EXPECT_EQ(enroll(*s, "pid-other").status, 200) << "the place stays free after the restart";
}

// Restore: the participant continues where they were with their row; when the place has been taken meanwhile
// the study holds one more than max_participants and refuses new enrolments until then. Restoring an active
// participant changes nothing; an unknown id is 404; without the admin token 401.
TEST_P(Timeouts, RestoreGivesTheParticipantBackTheirRow) {
  TempDir dir(GetParam());
  auto clock = std::make_shared<std::atomic<std::int64_t>>(kStart);
  auto s = server_at(dir, one_place_study(), clock);
  const Enrolled first = enroll(*s, "first-pid");
  ASSERT_EQ(s->post("/api/consent", first.token, {{"accept", true}}).status, 200);
  clock->fetch_add(3 * kMinute);
  const Enrolled second = enroll(*s, "second-pid");
  ASSERT_EQ(second.status, 200);

  EXPECT_EQ(s->post("/api/admin/participants/" + first.id + "/restore", "", Json::object()).status, 401);
  EXPECT_EQ(s->post("/api/admin/participants/p99999/restore", kAdmin, Json::object()).status, 404);
  const Reply restored = s->post("/api/admin/participants/" + first.id + "/restore", kAdmin, Json::object());
  ASSERT_EQ(restored.status, 200) << restored.text;
  EXPECT_EQ(restored.json["status"], "active");
  EXPECT_EQ(restored.json["latin_row"], first.row);
  EXPECT_EQ(restored.json["step"], "demographics") << "where they were";

  const Reply st = s->get("/api/state", first.token);
  ASSERT_EQ(st.status, 200) << st.text;
  EXPECT_EQ(st.json["step"], "demographics");
  EXPECT_EQ(s->post("/api/demographics", first.token, demographics()).status, 200);
  EXPECT_EQ(enroll(*s, "third-pid").status, 503) << "two hold places now, the cap is 1";
  EXPECT_EQ(csv_cell(s->csv("participants.csv"), first.id, "status"), "active");

  const Reply twice = s->post("/api/admin/participants/" + second.id + "/restore", kAdmin, Json::object());
  EXPECT_EQ(twice.status, 200);
  EXPECT_EQ(twice.json["status"], "active");
}

// Finished and declined participants never time out: they hold no waiting step.
TEST_P(Timeouts, DeclinedAndExcludedParticipantsAreNotTimedOut) {
  TempDir dir(GetParam());
  auto clock = std::make_shared<std::atomic<std::int64_t>>(kStart);
  auto study = one_place_study();
  study.testbed.max_participants = 10;
  auto s = server_at(dir, study, clock);
  const Enrolled declined = enroll(*s, "declines");
  ASSERT_EQ(s->post("/api/consent", declined.token, {{"accept", false}}).status, 200);
  const Enrolled excluded = enroll(*s, "excluded");
  ASSERT_EQ(s->post("/api/admin/participants/" + excluded.id + "/exclude", kAdmin, {{"excluded", true}}).status, 200);
  clock->fetch_add(60 * kMinute);
  EXPECT_EQ(listed(*s, declined.id)["status"], "declined");
  EXPECT_EQ(listed(*s, excluded.id)["status"], "active");
  EXPECT_EQ(s->get("/api/state", declined.token).status, 200);
}

// The completion code only at the end (the reply of /api/complete, the done state, the completion URL); the
// screened-out code only to a participant who declined the consent.
TEST_P(Timeouts, CompletionCodesOnlyAtTheirEnd) {
  TempDir dir(GetParam());
  Server s(dir, coded_study());

  const std::string declines = enroll_token(s);
  const Reply no = s.post("/api/consent", declines, {{"accept", false}});
  ASSERT_EQ(no.status, 200) << no.text;
  EXPECT_EQ(no.json["completion_code"], "SCREENED1");
  EXPECT_EQ(no.json["redirect_url"], "https://app.prolific.com/submissions/complete?cc=SCREENED1");
  const Reply st = s.get("/api/state", declines);
  EXPECT_EQ(st.json["step"], "declined");
  EXPECT_EQ(st.json["current"]["completion_code"], "SCREENED1");
  EXPECT_EQ(st.json["current"]["redirect_url"], "https://app.prolific.com/submissions/complete?cc=SCREENED1");
  EXPECT_EQ(st.text.find("C0MPLETE"), std::string::npos) << st.text;
  const Reply repeated = s.post("/api/consent", declines, {{"accept", true}});
  EXPECT_EQ(repeated.json["accept"], false) << "the stored answer";
  EXPECT_EQ(repeated.json["completion_code"], "SCREENED1");

  const std::string token = enroll_token(s);
  const Reply yes = s.post("/api/consent", token, {{"accept", true}});
  EXPECT_EQ(yes.text.find("SCREENED1"), std::string::npos) << yes.text;
  EXPECT_FALSE(yes.json.contains("completion_code")) << yes.text;
  ASSERT_EQ(s.post("/api/demographics", token, demographics()).status, 200);
  ASSERT_EQ(s.post("/api/instructions", token, {{"comprehension", comprehension_answers()}}).status, 200);
  for (int m = 1; m <= 3; ++m) {
    const std::string base = "/api/missions/" + std::to_string(m);
    ASSERT_EQ(s.post(base + "/start", token, {{"preference_health", 0.6}, {"initial_trust", 0.5}}).status, 200);
    for (int i = 1; i <= 3; ++i) {
      const std::string site = base + "/sites/" + std::to_string(i);
      const Reply state = s.get("/api/state", token);
      EXPECT_EQ(state.text.find("C0MPLETE"), std::string::npos) << "no code before the end";
      EXPECT_EQ(state.text.find("SCREENED1"), std::string::npos);
      ASSERT_EQ(s.post(site + "/choice", token, {{"action", i % 2}}).status, 200);
      ASSERT_EQ(s.post(site + "/trust", token, {{"trust_report", 0.5}}).status, 200);
    }
    const Reply q =
        s.post(base + "/questionnaire", token,
               {{"muir", {50, 60, 70, 80, 90, 40, 30, 20, 10}},
                {"reliance", {1, 2, 3, 4, 5, 6}},
                {"tlx", {{"mental", 40}, {"temporal", 30}, {"performance", 80}, {"effort", 50}, {"frustration", 20}}}});
    ASSERT_EQ(q.status, 200) << q.text;
  }
  EXPECT_EQ(s.get("/api/state", token).text.find("C0MPLETE"), std::string::npos) << "at the debrief: not yet";
  const Reply done = s.post("/api/complete", token, Json::object());
  ASSERT_EQ(done.status, 200) << done.text;
  EXPECT_EQ(done.json["completion_code"], "C0MPLETE");
  EXPECT_EQ(done.json["redirect_url"], "https://app.prolific.com/submissions/complete?cc=C0MPLETE");
  const Reply end = s.get("/api/state", token);
  EXPECT_EQ(end.json["current"]["completion_code"], "C0MPLETE");
  EXPECT_EQ(end.text.find("SCREENED1"), std::string::npos);
}

// [testbed] comprehension_attempts = 2: a first wrong check may be tried again; the second wrong one screens the
// participant out (step declined, the screened-out code and its URL, their place freed for the next in a 1-place
// study), stored once (a repeat gives the same end; a right answer afterwards changes nothing); a study without
// the limit lets them try again however often.
TEST_P(Timeouts, AComprehensionCheckWrongAtTheLastAttemptScreensOut) {
  TempDir dir(GetParam());
  auto study = coded_study();
  study.testbed.comprehension_attempts = 2;
  study.testbed.max_participants = 1;
  Server s(dir, study);
  Json wrong = comprehension_answers();
  const auto& q = study.testbed.comprehension.at(0);
  for (const auto& o : q.options) {
    if (o != q.answer) wrong[q.id] = o;
  }

  const std::string token = enroll_token(s);
  ASSERT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
  ASSERT_EQ(s.post("/api/demographics", token, demographics()).status, 200);
  const Reply first = s.post("/api/instructions", token, {{"comprehension", wrong}});
  ASSERT_EQ(first.status, 200) << first.text;
  EXPECT_EQ(first.json["correct"], false);
  EXPECT_EQ(first.json["step"], "instructions") << "one attempt left";
  EXPECT_FALSE(first.json.contains("completion_code")) << first.text;
  EXPECT_EQ(s.post("/api/studies/test-study/enroll", "", {{"recruitment", Json::object()}}).status, 503)
      << "the one place is held";

  const Reply second = s.post("/api/instructions", token, {{"comprehension", wrong}});
  ASSERT_EQ(second.status, 200) << second.text;
  EXPECT_EQ(second.json["correct"], false);
  EXPECT_EQ(second.json["wrong"], Json::array({q.id}));
  EXPECT_EQ(second.json["step"], "declined");
  EXPECT_EQ(second.json["completion_code"], "SCREENED1");
  EXPECT_EQ(second.json["redirect_url"], "https://app.prolific.com/submissions/complete?cc=SCREENED1");
  const Reply st = s.get("/api/state", token);
  EXPECT_EQ(st.json["step"], "declined");
  EXPECT_EQ(st.json["current"]["screened_out"], true) << st.text;
  EXPECT_EQ(st.json["current"]["completion_code"], "SCREENED1");
  EXPECT_EQ(st.text.find("C0MPLETE"), std::string::npos) << st.text;
  const Reply again = s.post("/api/instructions", token, {{"comprehension", comprehension_answers()}});
  ASSERT_EQ(again.status, 200) << again.text;
  EXPECT_EQ(again.json["correct"], false) << "the stored end, not the new answers";
  EXPECT_EQ(again.json["repeated"], true);
  EXPECT_EQ(again.json["completion_code"], "SCREENED1");
  EXPECT_EQ(s.post("/api/missions/1/start", token, {{"preference_health", 0.6}, {"initial_trust", 0.5}}).status, 409);
  const auto stored = s.store->answer(st.json["participant"].get<std::string>(), "instructions");
  ASSERT_TRUE(stored);
  EXPECT_EQ(Json::parse(*stored)["attempts"], 2);
  EXPECT_EQ(Json::parse(*stored)["screened_out"], true);
  EXPECT_EQ(s.post("/api/studies/test-study/enroll", "", {{"recruitment", Json::object()}}).status, 200)
      << "the place is freed";

  // No limit (the default): wrong answers may be tried again.
  TempDir other(GetParam());
  Server unlimited(other);
  const std::string t = enroll_token(unlimited);
  ASSERT_EQ(unlimited.post("/api/consent", t, {{"accept", true}}).status, 200);
  ASSERT_EQ(unlimited.post("/api/demographics", t, demographics()).status, 200);
  for (int k = 0; k < 4; ++k)
    EXPECT_EQ(unlimited.post("/api/instructions", t, {{"comprehension", wrong}}).json["step"], "instructions");
  EXPECT_EQ(unlimited.post("/api/instructions", t, {{"comprehension", comprehension_answers()}}).json["step"],
            "mission_start");
}

// source = loadtest: refused without the admin credential (401, and a wrong one counts towards the admin
// lock-out), marked with it, left out of every export and the admin report unless ?include=loadtest.
TEST_P(Timeouts, LoadTestParticipantsAreMarkedAndLeftOutOfTheExports) {
  TempDir dir(GetParam());
  Server s(dir);
  const Json as_loadtest = {{"recruitment", Json::object()}, {"source", "loadtest"}};
  const Reply none = s.post("/api/studies/test-study/enroll", "", as_loadtest);
  EXPECT_EQ(none.status, 401) << none.text;
  const Reply wrong = s.post("/api/studies/test-study/enroll", "not-the-admin-token-0123456789abcdef", as_loadtest);
  EXPECT_EQ(wrong.status, 401) << wrong.text;
  const Reply bad = s.post("/api/studies/test-study/enroll", "", {{"source", "robot"}});
  EXPECT_EQ(bad.status, 400);
  EXPECT_NE(bad.text.find("source"), std::string::npos) << bad.text;
  EXPECT_EQ(s.store->participants("test-study").size(), 0u) << "nothing enrolled";

  const Reply marked = s.post("/api/studies/test-study/enroll", kAdmin, as_loadtest);
  ASSERT_EQ(marked.status, 200) << marked.text;
  const std::string loadtest_id = marked.json["participant"];
  const std::string loadtest_token = marked.json["token"];
  EXPECT_NE(loadtest_token, kAdmin);
  ASSERT_EQ(s.post("/api/consent", loadtest_token, {{"accept", true}}).status, 200) << "it plays with its own token";
  const std::string human = enroll_token(s);
  const std::string human_id = s.store->participant_by_token(human)->id;
  EXPECT_EQ(s.store->participant(loadtest_id)->source, "loadtest");
  EXPECT_EQ(s.store->participant(human_id)->source, "human");

  const std::string csv = s.csv("participants.csv");
  EXPECT_EQ(csv.find(loadtest_id), std::string::npos) << csv;
  EXPECT_EQ(csv_cell(csv, human_id, "source"), "human");
  const std::string with = s.get("/api/admin/export/participants.csv?include=loadtest", kAdmin).text;
  EXPECT_EQ(csv_cell(with, loadtest_id, "source"), "loadtest") << with;
  EXPECT_EQ(csv_cell(with, human_id, "source"), "human");
  const std::string events = s.csv("events.csv");
  EXPECT_EQ(events.find(loadtest_id), std::string::npos);
  EXPECT_NE(s.get("/api/admin/export/events.csv?include=loadtest", kAdmin).text.find(loadtest_id), std::string::npos);
  const Reply other = s.get("/api/admin/export/participants.csv?include=everyone", kAdmin);
  EXPECT_EQ(other.status, 400);
  EXPECT_NE(other.text.find("include"), std::string::npos) << other.text;
  EXPECT_EQ(listed(s, loadtest_id)["source"], "loadtest") << "the admin list shows them, marked";
}

// A wrong admin credential on a load-test enrolment counts like one on the admin routes: the address is locked
// out after the same free tries (a participant's own enrolment is no admin call and stays open).
TEST_P(Timeouts, WrongLoadTestCredentialsLockTheAddressOut) {
  TempDir dir(GetParam());
  Server s(dir);
  const Json as_loadtest = {{"recruitment", Json::object()}, {"source", "loadtest"}};
  int locked = 0;
  for (int i = 0; i < 40 && locked == 0; ++i) {
    const Reply r = s.post("/api/studies/test-study/enroll", "wrong-admin-token-" + std::to_string(i), as_loadtest);
    if (r.status == 429)
      locked = i;
    else
      EXPECT_EQ(r.status, 401) << r.text;
  }
  ASSERT_GE(locked, 6) << "5 free tries and the 6th wrong one answered 401, as on the admin routes";
  EXPECT_EQ(s.post("/api/studies/test-study/enroll", "", {{"recruitment", Json::object()}}).status, 200)
      << "a participant's own enrolment from the address is not an admin call";
}

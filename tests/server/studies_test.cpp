// Several studies on one server, their lifecycle and their versions (issue 25, points 1–3; docs/api.md,
// "Studies"), over loopback on both stores.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "csv_rows.hpp"
#include "harness.hpp"
#include "tava/study/versions.hpp"

using namespace harness;

namespace {

class Studies : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !tava::test::postgres_test_url()) {
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
    }
  }
};

tava::study::Study named(const std::string& name) {
  auto s = short_study();
  s.name = name;
  return s;
}

Reply enroll(const Server& s, const std::string& study, const Json& extra = Json::object()) {
  Json body = {{"recruitment", Json::object()}};
  for (const auto& [k, v] : extra.items()) body[k] = v;
  return s.post("/api/studies/" + study + "/enroll", "", body);
}

Reply set_state(const Server& s, const std::string& study, const std::string& state) {
  return s.post("/api/admin/studies/" + study + "/state", kAdmin, {{"state", state}});
}

using tava::test::rows_of;

std::string export_of(const Server& s, const std::string& file, const std::string& study) {
  const Reply r = s.get("/api/admin/export/" + file + "?study=" + study, kAdmin);
  EXPECT_EQ(r.status, 200) << r.text;
  return r.text;
}

void play_mission(const Server& s, const std::string& token, int m) {
  const std::string base = "/api/missions/" + std::to_string(m);
  ASSERT_EQ(s.post(base + "/start", token, {{"preference_health", 0.6}, {"initial_trust", 0.5}}).status, 200);
  for (int i = 1; i <= 3; ++i) {
    const std::string site = base + "/sites/" + std::to_string(i);
    ASSERT_EQ(s.post(site + "/choice", token, {{"action", i % 2}, {"decision_ms", 900}}).status, 200);
    ASSERT_EQ(s.post(site + "/trust", token, {{"trust_report", 0.5}}).status, 200);
  }
}

}  // namespace

// Two studies on one server, the second added at run time from its study file: each its own participants,
// Latin square and exports; admin routes need ?study= (401 before the names for a stranger); after a restart the
// added study is served again, in the state it was left in.
TEST_P(Studies, TwoStudiesAreServedAndExportedApart) {
  TempDir dir(GetParam());
  {
    Server s(dir);
    EXPECT_EQ(s.post("/api/admin/studies", "", {{"toml", tava::study::to_toml(named("other-study"))}}).status, 401);
    const Reply added = s.post("/api/admin/studies", kAdmin, {{"toml", tava::study::to_toml(named("other-study"))}});
    ASSERT_EQ(added.status, 201) << added.text;
    EXPECT_EQ(added.json["state"], "draft");
    EXPECT_EQ(added.json["version"], 1);
    EXPECT_EQ(added.json["link"], "/s/other-study");
    ASSERT_EQ(set_state(s, "other-study", "live").status, 200);

    std::vector<std::string> a, b;
    for (int i = 0; i < 3; ++i) a.push_back(enroll(s, "test-study").json.value("token", ""));
    for (int i = 0; i < 2; ++i) b.push_back(enroll(s, "other-study").json.value("token", ""));
    EXPECT_EQ(enroll(s, "no-such-study").status, 404);
    // A participant's requests find their own study by the token alone.
    ASSERT_EQ(s.post("/api/consent", b[0], {{"accept", true}}).status, 200);
    EXPECT_EQ(s.store->participant_by_token(b[0])->progress.step, "demographics");
    EXPECT_EQ(s.store->participant_by_token(a[0])->progress.step, "consent");

    const Reply ambiguous = s.get("/api/admin/participants", kAdmin);
    EXPECT_EQ(ambiguous.status, 400);
    EXPECT_NE(ambiguous.json.value("error", "").find("test-study, other-study"), std::string::npos) << ambiguous.text;
    const Reply stranger = s.get("/api/admin/participants", "wrong-token-0123456789012345678901");
    EXPECT_EQ(stranger.status, 401);
    EXPECT_EQ(stranger.text.find("other-study"), std::string::npos) << "a stranger learns no study names";
    EXPECT_EQ(s.get("/api/admin/participants?study=nope", kAdmin).status, 404);

    const auto pa = rows_of(export_of(s, "participants.csv", "test-study"));
    const auto pb = rows_of(export_of(s, "participants.csv", "other-study"));
    ASSERT_EQ(pa.size(), 3u);
    ASSERT_EQ(pb.size(), 2u);
    for (const auto& r : pa) EXPECT_EQ(r.at("study"), "test-study");
    for (const auto& r : pb) EXPECT_EQ(r.at("study"), "other-study");
    // Each study's Latin square counts its own participants: rows 0, 1, 2 and 0, 1.
    std::vector<int> rows_a, rows_b;
    for (const auto& p : s.store->participants("test-study")) rows_a.push_back(p.latin_row);
    for (const auto& p : s.store->participants("other-study")) rows_b.push_back(p.latin_row);
    EXPECT_EQ(rows_a, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(rows_b, (std::vector<int>{0, 1}));
    const Reply list = s.get("/api/admin/participants?study=other-study", kAdmin);
    ASSERT_EQ(list.status, 200);
    EXPECT_EQ(list.json["participants"].size(), 2u);

    const Reply studies = s.get("/api/admin/studies", kAdmin);
    ASSERT_EQ(studies.status, 200);
    ASSERT_EQ(studies.json["studies"].size(), 2u);
    EXPECT_EQ(studies.json["studies"][0]["name"], "test-study");
    EXPECT_EQ(studies.json["studies"][1]["state"], "live");
    EXPECT_EQ(s.get("/s/other-study").status, 200);
    EXPECT_NE(s.get("/s/no-such-study").text.find("This study link does not work"), std::string::npos);
    ASSERT_EQ(set_state(s, "other-study", "paused").status, 200);
  }
  Server again(dir);  // the command line gives test-study only
  EXPECT_EQ(again.studies->add_stored(), (std::vector<std::string>{"other-study"}));
  const Reply studies = again.get("/api/admin/studies", kAdmin);
  ASSERT_EQ(studies.json["studies"].size(), 2u);
  EXPECT_EQ(studies.json["studies"][1]["name"], "other-study");
  EXPECT_EQ(studies.json["studies"][1]["state"], "paused");
  EXPECT_EQ(rows_of(export_of(again, "participants.csv", "other-study")).size(), 2u);
}

// A study file that does not validate is refused naming the key; nothing is served or stored.
TEST_P(Studies, AnUploadedStudyFileIsValidatedNamingTheKey) {
  TempDir dir(GetParam());
  Server s(dir);
  std::string text = tava::study::to_toml(named("bad-study"));
  const auto at = text.find("gamma = ");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, text.find('\n', at) - at, "gamma = 7");
  const Reply r = s.post("/api/admin/studies", kAdmin, {{"toml", text}});
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.json.value("error", "").find("model.gamma"), std::string::npos) << r.text;
  const Reply unknown = s.post("/api/admin/studies", kAdmin, {{"toml", "name = \"x\"\nfoo = 1\n"}});
  EXPECT_EQ(unknown.status, 400);
  EXPECT_NE(unknown.json.value("error", "").find("foo"), std::string::npos) << unknown.text;
  EXPECT_EQ(s.get("/api/admin/studies", kAdmin).json["studies"].size(), 1u);
  EXPECT_TRUE(s.store->study_versions("bad-study").empty());
  EXPECT_EQ(set_state(s, "test-study", "asleep").json.value("error", ""),
            "state: 'asleep' is not a study state (draft, pilot, live, paused, closed)");
  EXPECT_EQ(set_state(s, "nope", "live").status, 404);
}

// Each transition of the lifecycle, with the codes of libs/protocol: draft refuses everyone, pilot takes pilot
// links only, live everyone, paused no new participant while a running one continues, closed is read-only; the
// state survives a restart.
TEST_P(Studies, TheLifecycleGatesEnrolmentAndWrites) {
  TempDir dir(GetParam());
  std::string running;
  {
    Server s(dir);
    ASSERT_EQ(s.post("/api/admin/studies", kAdmin, {{"toml", tava::study::to_toml(named("life"))}}).status, 201);
    const Reply draft = enroll(s, "life");
    EXPECT_EQ(draft.status, 403);
    EXPECT_EQ(draft.json["code"], "study_not_open");

    const std::string code =
        s.post("/api/admin/pilot-links?study=life", kAdmin, {{"label", "lab"}}).json.value("code", "");
    ASSERT_FALSE(code.empty());
    EXPECT_EQ(enroll(s, "life", {{"pilot", code}}).json["code"], "study_not_open") << "not in a draft";
    ASSERT_EQ(set_state(s, "life", "pilot").status, 200);
    EXPECT_EQ(enroll(s, "life").json["code"], "study_not_open") << "pilot: pilot links only";
    const Reply pilot = enroll(s, "life", {{"pilot", code}});
    ASSERT_EQ(pilot.status, 200) << pilot.text;
    EXPECT_TRUE(s.store->participant_by_token(pilot.json.value("token", ""))->pilot);

    ASSERT_EQ(set_state(s, "life", "live").status, 200);
    const Json prolific = {{"PROLIFIC_PID", "runner"}, {"SESSION_ID", "session-1"}};
    const Reply live = enroll(s, "life", {{"recruitment", prolific}});
    ASSERT_EQ(live.status, 200) << live.text;
    running = live.json.value("token", "");
    EXPECT_EQ(enroll(s, "life", {{"pilot", code}}).status, 200) << "pilot links work when live too";

    ASSERT_EQ(set_state(s, "life", "paused").status, 200);
    const Reply paused = enroll(s, "life");
    EXPECT_EQ(paused.status, 503);
    EXPECT_EQ(paused.json["code"], "study_paused");
    EXPECT_EQ(enroll(s, "life", {{"pilot", code}}).json["code"], "study_paused");
    // The running participant continues, also when their page enrols again with their token.
    EXPECT_EQ(s.post("/api/consent", running, {{"accept", true}}).status, 200);
    const Reply again = s.post("/api/studies/life/enroll", running, {{"recruitment", prolific}});
    EXPECT_EQ(again.status, 200) << again.text;
    EXPECT_EQ(again.json.value("token", ""), running);
    EXPECT_EQ(s.post("/api/studies/life/enroll", running, {{"recruitment", Json::object()}}).json["code"],
              "study_paused")
        << "a token without its recruitment id would be a new participant";
    EXPECT_EQ(s.post("/api/demographics", running, demographics()).status, 200);

    ASSERT_EQ(set_state(s, "life", "closed").status, 200);
    const Reply closed = enroll(s, "life");
    EXPECT_EQ(closed.status, 410);
    EXPECT_EQ(closed.json["code"], "study_closed");
    const Reply write = s.post("/api/instructions", running, {{"comprehension", comprehension_answers()}});
    EXPECT_EQ(write.status, 410);
    EXPECT_EQ(write.json["code"], "study_closed");
    EXPECT_EQ(s.post("/api/events", running, {{"events", Json::array({Json::object()})}}).json["code"], "study_closed");
    EXPECT_EQ(s.store->participant_by_token(running)->progress.step, "instructions") << "nothing stored";
    EXPECT_EQ(s.get("/api/state", running).status, 200) << "reads still work";
    EXPECT_EQ(rows_of(export_of(s, "participants.csv", "life")).size(), 1u);
    // The other study is not affected.
    EXPECT_EQ(enroll(s, "test-study").status, 200);
  }
  Server again(dir);
  again.studies->add_stored();
  EXPECT_EQ(enroll(again, "life").json["code"], "study_closed") << "the state is stored";
  EXPECT_EQ(again.post("/api/instructions", running, {{"comprehension", comprehension_answers()}}).status, 410);
}

// A restart with changed participant-facing texts serves version 2 beside version 1 (participants.csv and
// missions.csv record the version each participant saw); a design change is refused naming the key, at a
// restart and at an upload alike.
TEST_P(Studies, TextChangesAreVersionsAndDesignChangesAreRefused) {
  TempDir dir(GetParam());
  std::string first;
  {
    Server s(dir);
    EXPECT_EQ(s.service->version(), 1);
    first = enroll(s, "test-study").json.value("token", "");
    pass_intro(s, first);
    play_mission(s, first, 1);
  }
  auto changed = short_study();
  changed.testbed.consent_text = "A corrected consent text (a typo fixed).";
  std::string second;
  {
    Server s(dir, changed);
    EXPECT_EQ(s.service->version(), 2);
    second = enroll(s, "test-study").json.value("token", "");
    pass_intro(s, second);
    play_mission(s, second, 1);
    const Reply state = s.get("/api/state", second);
    EXPECT_NE(state.text.find("A corrected consent text"), std::string::npos) << "version 2 is served";
    std::map<std::string, std::string> version_of;
    for (const auto& r : rows_of(s.csv("participants.csv"))) version_of[r.at("participant")] = r.at("study_version");
    EXPECT_EQ(version_of, (std::map<std::string, std::string>{{"p00001", "1"}, {"p00002", "2"}}));
    std::map<std::string, std::string> mission_version;
    for (const auto& r : rows_of(s.csv("missions.csv"))) mission_version[r.at("participant")] = r.at("study_version");
    EXPECT_EQ(mission_version, version_of);
    // The first participant continues under the same design.
    const Json questionnaire = {
        {"muir", {50, 60, 70, 80, 90, 40, 30, 20, 10}},
        {"reliance", {1, 2, 3, 4, 5, 6}},
        {"tlx", {{"mental", 40}, {"temporal", 30}, {"performance", 80}, {"effort", 50}, {"frustration", 20}}}};
    EXPECT_EQ(s.post("/api/missions/1/questionnaire", first, questionnaire).status, 200);
    EXPECT_EQ(s.post("/api/missions/2/start", first, {{"preference_health", 0.5}, {"initial_trust", 0.5}}).status, 200);
    // An upload with the same texts again changes nothing; one with other texts is version 3.
    const Reply same = s.post("/api/admin/studies", kAdmin, {{"toml", tava::study::to_toml(changed)}});
    EXPECT_EQ(same.status, 200) << same.text;
    EXPECT_EQ(same.json["version"], 2);
    auto third = changed;
    third.testbed.debrief_text = "Thank you; the debrief, reworded.";
    EXPECT_EQ(s.post("/api/admin/studies", kAdmin, {{"toml", tava::study::to_toml(third)}}).json["version"], 3);
    auto design = changed;
    design.model.kappa = 0.5;
    const Reply refused = s.post("/api/admin/studies", kAdmin, {{"toml", tava::study::to_toml(design)}});
    EXPECT_EQ(refused.status, 400);
    EXPECT_NE(refused.json.value("error", "").find("model.kappa"), std::string::npos) << refused.text;
  }
  auto design = changed;
  design.sites = 4;
  design.layout.sites = 4;
  try {
    Server s(dir, design);
    ADD_FAILURE() << "a design change was served";
  } catch (const tava::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("in sites"), std::string::npos) << e.what();
  }
  const auto versions = tava::store::open_store(dir.db())->study_versions("test-study");
  ASSERT_EQ(versions.size(), 3u);
  EXPECT_EQ(versions[1].version, 2);
}

INSTANTIATE_TEST_SUITE_P(Backends, Studies, ::testing::Values(Backend::sqlite, Backend::postgres),
                         [](const ::testing::TestParamInfo<Backend>& param) {
                           return tava::test::backend_name(param.param);
                         });

// The split of a definition into design and participant-facing texts (libs/study versions.hpp).
TEST(StudyVersions, TextsAndDesignAreToldApart) {
  const auto a = short_study();
  auto b = a;
  EXPECT_FALSE(tava::study::study_differences(a, b).any());
  b.testbed.consent_text = "other";
  b.testbed.contact = "someone@example.org";
  b.questionnaires.front().items.front().text = "reworded";
  auto d = tava::study::study_differences(a, b);
  EXPECT_TRUE(d.design.empty());
  EXPECT_EQ(d.texts, (std::vector<std::string>{"testbed.consent_text", "testbed.contact",
                                               "questionnaire." + a.questionnaires.front().id}));
  b.model.gamma = 0.5;
  b.testbed.max_participants = 7;  // operational: neither
  b.questionnaires.front().items.front().reverse = !b.questionnaires.front().items.front().reverse;
  d = tava::study::study_differences(a, b);
  EXPECT_EQ(d.design, (std::vector<std::string>{"model.gamma", "questionnaire." + a.questionnaires.front().id}));
}

// The encoders of the service's results (encode.hpp): each known struct gives exactly the JSON text of
// docs/api.md (keys, ints as ints, absent optionals left out or null as the reply has them).
#include "tava/server/encode.hpp"

#include <gtest/gtest.h>

namespace {

using namespace tava::server;

SitePrompt prompt() {
  return {1, 2, 3, 0.25, 1, {20.0, 35.0}, 95.0, 40.0, {{0.25, 0.5}, {0.75, 0.5}}, 2, {}};
}

TEST(Encode, ParticipantFlowReplies) {
  EXPECT_EQ(encode(EnrollResult{"t", "p1", Step::consent, true, "tab1"}).dump(),
            R"({"participant":"p1","resumed":true,"state":"consent","tab":"tab1","token":"t"})");
  EXPECT_EQ(encode(prompt()).dump(),
            R"({"after_scan":0.25,"health":95.0,"map":{"current":2,"route":[[0.25,0.5],[0.75,0.5]]},"mission":1,)"
            R"("recommendation":1,"search_time_s":{"alone":20.0,"armored":35.0},"site":2,"sites":3,"time_s":40.0})");
  EXPECT_EQ(encode(ConsentResult{true, Step::demographics, true}).dump(),
            R"({"accept":true,"repeated":true,"step":"demographics"})");
  EXPECT_EQ(encode(ConsentResult{false, Step::declined}).dump(),
            R"({"accept":false,"completion_code":null,"redirect_url":null,"step":"declined"})");
  EXPECT_EQ(encode(ConsentResult{false, Step::declined, false, "https://x.org/?cc=S1", "S1"}).dump(),
            R"({"accept":false,"completion_code":"S1","redirect_url":"https://x.org/?cc=S1","step":"declined"})");
  EXPECT_EQ(encode(StepResult{Step::instructions}).dump(), R"({"step":"instructions"})");
  EXPECT_EQ(encode(InstructionsResult{false, {"q1", "q2"}, Step::instructions, std::nullopt}).dump(),
            R"({"correct":false,"step":"instructions","wrong":["q1","q2"]})");
  EXPECT_EQ(encode(InstructionsResult{true, {}, Step::mission_start, 1}).dump(),
            R"({"correct":true,"mission":1,"step":"mission_start","wrong":[]})");
  EXPECT_EQ(encode(MissionStartResult{1, 3, 0.5, 0.75, Step::site, 1, false, {}}).dump(),
            R"({"initial_trust":0.75,"mission":1,"preference_health":0.5,"site":1,"sites":3,"step":"site"})");
  EXPECT_EQ(encode(MissionStartResult{1, 3, 0.5, 0.75, Step::trust, std::nullopt, true, {}}).dump(),
            R"({"initial_trust":0.75,"mission":1,"preference_health":0.5,"repeated":true,"sites":3,"step":"trust"})");
  EXPECT_EQ(encode(ChoiceResult{{1, 95.0, 55.0, -5.0, 20.0, {}, {}}, 0, Step::trust, false, 1000, 998}).dump(),
            R"({"action":0,"health":95.0,"health_lost":-5.0,"step":"trust","threat":1,"time_s":55.0,)"
            R"("time_taken_s":20.0,"wait_ms":1000,"wait_ms_left":998})");
  EXPECT_EQ(encode(ChoiceResult{{0, 100.0, 35.0, 0.0, 35.0, {}, {}}, 1, std::nullopt, true}).dump(),
            R"({"action":1,"health":100.0,"health_lost":0.0,"repeated":true,"threat":0,"time_s":35.0,)"
            R"("time_taken_s":35.0,"wait_ms":0,"wait_ms_left":0})");
  EXPECT_EQ(encode(TrustResult{Step::site, 0.5, Step::site, true}).dump(),
            R"({"next":"site","repeated":true,"step":"site","trust_report":0.5})");
  EXPECT_EQ(encode(QuestionnaireResult{Step::mission_start, Step::mission_start}).dump(),
            R"({"next":"mission_start","step":"mission_start"})");
  EXPECT_EQ(encode(CompleteResult{std::nullopt, Step::done}).dump(),
            R"({"completion_code":null,"redirect_url":null,"step":"done"})");
  EXPECT_EQ(encode(CompleteResult{"https://x.org/c", Step::done, true, "C0DE"}).dump(),
            R"({"completion_code":"C0DE","redirect_url":"https://x.org/c","repeated":true,"step":"done"})");
}

TEST(Encode, StateHasTheConfigTheStepsAndTheCurrentStep) {
  StateResult s;
  s.participant = "p1", s.study = "st", s.step = Step::trust, s.mission = 1, s.site = 2, s.pilot = true;
  s.missions = {{1, 3, 101}};
  TestbedConfig& c = s.config;
  c.consent_text = "c", c.instructions_text = "i", c.debrief_text = "d";
  c.comprehension = {{"q1", "Why?", {"a", "b"}}};
  c.sites = 3, c.missions = 1, c.start_health = 100.0, c.health_loss = 5.0, c.search_time_s = {20.0, 35.0};
  c.trust_slider_step = 0.02, c.robot_ms = 15000, c.search_ms = 1000, c.has_completion_url = false;
  s.chosen = ChosenSite{{1, 95.0, 55.0, -5.0, 20.0, {}, {}}, 2, 0.25, 1, 0, 1234};
  s.last_trust_report = 0.5;
  const Json j = encode(s);
  EXPECT_EQ(j.at("config").dump(),
            R"({"comprehension":[{"id":"q1","options":["a","b"],"question":"Why?"}],"consent_text":"c",)"
            R"("contact":"","debrief_text":"d","ethics_approval":"","has_completion_url":false,"health_loss":5.0,)"
            R"("institution":"","instructions_text":"i",)"
            R"("missions":1,"search_time_s":{"alone":20.0,)"
            R"("armored":35.0},"sites":3,"start_health":100.0,"timing":{"robot_ms":15000,"search_ms":1000},)"
            R"("trust_slider_step":0.02})");
  EXPECT_EQ(j.at("current").dump(),
            R"({"action":0,"after_scan":0.25,"health":95.0,"health_lost":-5.0,"last_trust_report":0.5,)"
            R"("recommendation":1,"site":2,"threat":1,"time_s":55.0,"time_taken_s":20.0,"wait_ms_left":1234})");
  Json rest = j;
  rest.erase("config"), rest.erase("current");
  EXPECT_EQ(rest.at("steps"), steps_json());
  rest.erase("steps");
  EXPECT_EQ(rest.at("questionnaires").dump(), "[]");
  rest.erase("questionnaires");
  // The protocol's tables (libs/protocol) for the page: added beside the reply's earlier keys.
  EXPECT_EQ(rest.at("placements").dump(), R"({"debrief":"end","demographics":"pre-experiment",)"
                                          R"("mission_start":"pre-mission","questionnaire":"post-mission"})");
  EXPECT_EQ(rest.at("endpoints").size(), 13u);
  EXPECT_EQ(rest.at("endpoints").at("choice").dump(),
            R"({"answers":"site","method":"POST","path":"/api/missions/:m/sites/:i/choice"})");
  EXPECT_EQ(rest.at("endpoints").at("prompt").dump(), R"({"method":"GET","path":"/api/missions/:m/sites/:i"})");
  EXPECT_EQ(rest.at("recruitment_keys").size(), 6u);
  EXPECT_EQ(rest.at("recruitment_keys").at(4).dump(), R"({"key":"assignmentId","platform":"mturk","role":"session"})");
  EXPECT_EQ(rest.at("error_codes").size(), 24u);
  EXPECT_EQ(rest.at("error_codes").at("study_closed"), 410);
  EXPECT_EQ(rest.at("error_codes").at("timed_out"), 410);
  EXPECT_EQ(rest.at("error_codes").at("too_early"), 409);
  EXPECT_EQ(rest.at("error_codes").at("rate_limited"), 429);
  for (const char* key : {"placements", "endpoints", "recruitment_keys", "error_codes"}) rest.erase(key);
  EXPECT_EQ(rest.dump(), R"({"mission":1,"missions":[{"layout_seed":101,"position":1,"sites":3}],"participant":"p1",)"
                         R"("pilot":true,"site":2,"step":"trust","study":"st"})");
  s.chosen.reset(), s.last_trust_report.reset();
  s.prompt = prompt();
  EXPECT_EQ(encode(s).at("current"), encode(prompt()));
  s.prompt.reset(), s.done = true;
  EXPECT_EQ(encode(s).at("current").dump(), R"({"completion_code":null,"redirect_url":null})");
  s.done = false;
  EXPECT_EQ(encode(s).at("current").dump(), "{}");
  EXPECT_EQ(steps_json().at(0).dump(), R"({"final":false,"phase":"before","step":"consent"})");
  // The questionnaires: each definition with its items in the participant's order (the page's only source).
  tava::study::Questionnaire q;
  q.id = "mood", q.title = "Mood", q.placement = tava::study::Placement::pre_mission;
  q.items.resize(2);
  q.items[0].id = "a", q.items[0].text = "A?";
  q.items[1].id = "b", q.items[1].text = "B?";
  q.items[1].type = tava::study::ResponseType::choice, q.items[1].options = {"x", "y"};
  s.questionnaires = {{&q, {1, 0}}};
  EXPECT_EQ(encode(s).at("questionnaires").dump(),
            R"([{"id":"mood","intro":"","items":[{"id":"b","options":["x","y"],"required":true,"text":"B?",)"
            R"("type":"choice"},{"anchors":[],"id":"a","points":7,"required":true,"text":"A?","type":"likert"}],)"
            R"("placement":"pre-mission","title":"Mood"}])");
}

ParticipantSummary summary() {
  return {"p1", {{"PROLIFIC_PID", "x"}}, false, true, Step::site, 1, 2, 3, {"aligned", "non-learner"}, "t0", "t1"};
}

TEST(Encode, AdminReplies) {
  const std::string s =
      R"({"condition_order":["aligned","non-learner"],"excluded":true,"id":"p1","latin_row":3,"mission":1,)"
      R"("pilot":false,"recruitment":{"PROLIFIC_PID":"x"},"site":2,"source":"human","started":"t0","status":"active",)"
      R"("step":"site","updated":"t1"})";
  EXPECT_EQ(encode(summary()).dump(), s);
  EXPECT_EQ(encode(ParticipantEvent{summary(), std::nullopt}).dump(), R"({"participant":)" + s + "}");
  EXPECT_EQ(encode(ParticipantEvent{summary(), TrialEvent{1, 2, "aligned", 0.5, 0.25}}).dump(),
            R"({"participant":)" + s +
                R"(,"trial":{"mission":1,"site":2,"strategy":"aligned","trust_estimate":0.25,"trust_report":0.5}})");
  const ParticipantList list{"st",
                             3,
                             500,
                             60.0,
                             {{summary(), 250.5, 61.0, true, 3, "phone", 12.5, 2, false},
                              {summary(), std::nullopt, std::nullopt, false, 0, "", 0.0, 0, false}}};
  const Json l = encode(list);
  EXPECT_EQ(l.at("steps"), steps_json());
  EXPECT_EQ(l.at("participants").at(0).at("median_answer_gap_ms").dump(), "250.5");
  EXPECT_EQ(l.at("participants").at(0).at("flag_fast"), true);
  EXPECT_EQ(l.at("participants").at(1).at("median_answer_gap_ms").dump(), "null");
  Json first = l.at("participants").at(0);
  EXPECT_EQ(l.at("participants").at(0).at("device"), "phone");
  EXPECT_EQ(l.at("participants").at(1).at("device").dump(), "null");
  EXPECT_EQ(l.at("participants").at(0).at("hidden_s").dump(), "12.5");
  EXPECT_EQ(l.at("participants").at(0).at("reloads").dump(), "2");
  EXPECT_EQ(l.at("participants").at(0).at("flag_hidden"), false);
  EXPECT_EQ(l.at("participants").at(0).at("median_decision_ms").dump(), "61.0");
  EXPECT_EQ(l.at("participants").at(1).at("median_decision_ms").dump(), "null");
  EXPECT_EQ(l.at("participants").at(0).at("tab_conflicts").dump(), "3");
  for (const char* key : {"median_answer_gap_ms", "median_decision_ms", "flag_fast", "tab_conflicts", "device",
                          "hidden_s", "reloads", "flag_hidden"})
    first.erase(key);
  EXPECT_EQ(first.dump(), s);
  EXPECT_EQ(l.at("flag_hidden_s").dump(), "60.0");
  EXPECT_EQ(l.at("study"), "st");
  EXPECT_EQ(l.at("sites").dump(), "3");
  EXPECT_EQ(l.at("fast_answer_ms").dump(), "500");
  EXPECT_EQ(l.size(), 6u);
  EXPECT_EQ(encode(EventsResult{3}).dump(), R"({"stored":3})");
  EXPECT_EQ(encode(TrustHistory{"p1", {{1, "aligned", 0.5, {{1, 0.75, 0.5, 0.25, {}}}}}}).dump(),
            R"({"missions":[{"initial_trust":0.5,"mission":1,"sites":[{"health_weight_estimate":0.25,"site":1,)"
            R"("trust_estimate":0.5,"trust_report":0.75}],"strategy":"aligned"}],"participant":"p1"})");
}

TEST(Encode, CredentialReplies) {
  CredentialView key;
  key.id = "k-1", key.label = "lab", key.origin = "admin", key.created = "t0", key.agent_key = true, key.uses = 2;
  key.max_agents = 10, key.max_sites = 40, key.active = true, key.key = "ak_x";
  EXPECT_EQ(encode(key).dump(),
            R"({"active":true,"agents":2,"created":"t0","id":"k-1","key":"ak_x","label":"lab","max_agents":10,)"
            R"("max_sites":40,"origin":"admin","revoked":null})");
  CredentialView link;
  link.id = "l-1", link.label = "pilot", link.origin = "admin", link.created = "t0", link.revoked = "t2";
  link.uses = 1;
  EXPECT_EQ(encode(link).dump(),
            R"({"created":"t0","id":"l-1","label":"pilot","origin":"admin","participants":1,"revoked":"t2"})");
  link.code = "c", link.link = "/s/st?pilot=c";
  EXPECT_EQ(encode(link).at("link"), "/s/st?pilot=c");
  EXPECT_EQ(encode(link).at("code"), "c");
  EXPECT_EQ(encode(CredentialList{"st", false, {}}).dump(), R"({"links":[],"study":"st"})");
  EXPECT_EQ(encode(CredentialList{"st", true, {key}}).dump(),
            R"({"keys":[)" + encode(key).dump() + R"(],"study":"st"})");
}

TEST(Encode, AgentRepliesAndTheStoredSiteReadBack) {
  EXPECT_EQ(encode(AgentCreated{"a-1", "t", 3, "aligned", "st"}).dump(),
            R"({"agent_id":"a-1","sites":3,"strategy":"aligned","study":"st","token":"t"})");
  const AgentPrompt p{2, 3, 0.25, 1, {-1.5, 2.0}, 0.5, false, "", {}};
  EXPECT_EQ(encode(p).dump(),
            R"({"after_scan":0.25,"q":[-1.5,2.0],"recommendation":1,"site":2,"sites":3,"trust_estimate":0.5})");
  AgentOutcome o;
  o.record.trust_estimate = 0.5, o.record.weight_estimates = {0.25, 0.75}, o.record.amounts = {95.0, 140.0};
  o.belief_updated = true, o.site = 2, o.after_scan = 0.25, o.recommendation = 1, o.action = 0, o.threat = 1;
  o.trust_report = 0.75, o.finished = false;
  const Json j = encode(o);
  EXPECT_EQ(j.at("belief_updated"), true);
  EXPECT_EQ(j.at("trust_estimate").dump(), "0.5");
  EXPECT_EQ(j.at("health_weight_estimate").dump(), "0.25");
  EXPECT_EQ(j.at("site").dump(), "2");
  EXPECT_EQ(j.at("action").dump(), "0");
  EXPECT_EQ(j.at("threat").dump(), "1");
  EXPECT_EQ(j.at("trust_report").dump(), "0.75");
  EXPECT_EQ(j.at("finished"), false);
  EXPECT_FALSE(j.contains("repeated"));
  EXPECT_FALSE(j.contains("prompt"));
  // Every other key is a record column of trials.csv.
  for (const auto& [key, value] : j.items()) {
    const auto cols = tava::study::trial_column_names(tava::study::Schema{});
    const Json record = tava::study::to_json(tava::study::TrialRow{o.record}, tava::study::Fields::record);
    const bool column = std::find(cols.begin(), cols.end(), key) != cols.end() && record.contains(key);
    EXPECT_TRUE(column || key == "belief_updated" || key == "site" || key == "after_scan" || key == "recommendation" ||
                key == "action" || key == "threat" || key == "trust_report" || key == "finished")
        << key;
  }
  AgentSite site{o, p};
  const Json stored = encode(site);
  EXPECT_EQ(stored.at("prompt"), encode(p));
  // The stored form reads back to the same replies, byte for byte.
  const AgentSite back = decode_agent_site(Json::parse(stored.dump()));
  EXPECT_EQ(encode(back).dump(), stored.dump());
  EXPECT_EQ(encode(back.outcome).dump(), j.dump());
  o.repeated = true;
  EXPECT_EQ(encode(o).at("repeated"), true);
  const AgentState state{"a-1", "st", "p", "aligned", 0.5, 3, std::nullopt, true, {site}};
  const Json sj = encode(state);
  EXPECT_EQ(sj.at("records").dump(), "[" + stored.dump() + "]");
  Json rest = sj;
  rest.erase("records");
  EXPECT_EQ(rest.dump(),
            R"({"agent_id":"a-1","finished":true,"initial_trust":0.5,"participant":"p","site":null,"sites":3,)"
            R"("strategy":"aligned","study":"st"})");
  EXPECT_EQ(encode(AgentState{"a-1", "st", "p", "aligned", 0.5, 3, 2, false, {}}).at("site").dump(), "2");
}

}  // namespace

// The participant protocol's tables (libs/protocol) on their own: the step names (what the API sends and
// databases hold: they may never change), every allowed transition with the mission and site it leads to,
// that every other (step, answer) pair is refused, the kinds the once-only answers are stored under, the
// endpoints and their paths, the placements (the study's), the recruitment keys and the error codes.
#include "tava/protocol/protocol.hpp"

#include <gtest/gtest.h>

#include <set>

#include "tava/study/questionnaire.hpp"

using namespace tava::protocol;

TEST(Protocol, StepNamesAreTheStoredOnesAndRoundTrip) {
  std::vector<std::string> names;
  for (const auto& s : kSteps) {
    names.emplace_back(s.name);
    EXPECT_EQ(step_from_string(s.name), s.step);
    EXPECT_EQ(to_string(s.step), s.name);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"consent", "declined", "demographics", "instructions", "mission_start",
                                             "site", "trust", "questionnaire", "debrief", "done"}));
  EXPECT_FALSE(step_from_string("Consent").has_value());
  EXPECT_FALSE(step_from_string("").has_value());
  EXPECT_EQ(kEnrolled, (Position{Step::consent, 0, 0}));
  // Only a declined participant gives up their Latin-square row; declined and done are the ends.
  for (const auto& s : kSteps) {
    EXPECT_EQ(s.holds_slot, s.step != Step::declined) << s.name;
    EXPECT_EQ(s.final, s.step == Step::declined || s.step == Step::done) << s.name;
  }
}

TEST(Protocol, EveryAllowedTransitionLeadsWhereTheFlowSays) {
  struct Case {
    Answer answer;
    Position from, to;
    int mission, site;  // what the call names
  };
  const std::vector<Case> cases{
      {Answer::accept_consent, {Step::consent, 0, 0}, {Step::demographics, 0, 0}, 0, 0},
      {Answer::decline_consent, {Step::consent, 0, 0}, {Step::declined, 0, 0}, 0, 0},
      {Answer::demographics, {Step::demographics, 0, 0}, {Step::instructions, 0, 0}, 0, 0},
      {Answer::instructions, {Step::instructions, 0, 0}, {Step::mission_start, 1, 0}, 0, 0},
      {Answer::screen_out, {Step::instructions, 0, 0}, {Step::declined, 0, 0}, 0, 0},
      {Answer::start_mission, {Step::mission_start, 2, 0}, {Step::site, 2, 1}, 2, 0},
      {Answer::choice, {Step::site, 2, 5}, {Step::trust, 2, 5}, 2, 5},
      {Answer::trust_report, {Step::trust, 2, 5}, {Step::site, 2, 6}, 2, 5},
      {Answer::last_trust_report, {Step::trust, 2, 40}, {Step::questionnaire, 2, 0}, 2, 40},
      {Answer::questionnaire, {Step::questionnaire, 2, 0}, {Step::mission_start, 3, 0}, 2, 0},
      {Answer::last_questionnaire, {Step::questionnaire, 3, 0}, {Step::debrief, 0, 0}, 3, 0},
      {Answer::complete, {Step::debrief, 0, 0}, {Step::done, 0, 0}, 0, 0},
  };
  ASSERT_EQ(cases.size(), kTransitions.size()) << "a case per transition";
  for (const auto& c : cases) {
    const std::string what(transition(c.answer).name);
    EXPECT_TRUE(allowed(c.from, c.answer, c.mission, c.site)) << what;
    EXPECT_EQ(next(c.from, c.answer), c.to) << what;
    // Another step: refused.
    for (const auto& s : kSteps) {
      if (s.step == c.from.step) continue;
      EXPECT_FALSE(allowed({s.step, c.from.mission, c.from.site}, c.answer, c.mission, c.site))
          << what << " at " << s.name;
    }
    // The right step, another mission or site than the call names: refused where the call names them.
    const Scope scope = transition(c.answer).scope;
    EXPECT_EQ(allowed(c.from, c.answer, c.mission + 1, c.site), scope == Scope::participant) << what;
    EXPECT_EQ(allowed(c.from, c.answer, c.mission, c.site + 1), scope != Scope::site) << what;
  }
}

TEST(Protocol, EveryStepButTheFinalOnesHasAnAnswerAndEveryStepIsReached) {
  std::set<Step> left, reached{kEnrolled.step};
  for (const auto& t : kTransitions) left.insert(t.from), reached.insert(t.to);
  for (const auto& s : kSteps) {
    EXPECT_EQ(left.count(s.step) == 1, !s.final) << s.name;
    EXPECT_EQ(reached.count(s.step), 1u) << s.name;
  }
}

TEST(Protocol, OnceOnlyAnswersKeepTheirStoredKinds) {
  EXPECT_EQ(answer_kind(Answer::accept_consent), "consent");
  EXPECT_EQ(answer_kind(Answer::decline_consent), "consent");
  EXPECT_EQ(answer_kind(Answer::demographics), "demographics");
  EXPECT_EQ(answer_kind(Answer::instructions), "instructions");
  EXPECT_EQ(answer_kind(Answer::questionnaire, 2), "questionnaire-2");
  EXPECT_EQ(answer_kind(Answer::last_questionnaire, 3), "questionnaire-3");
  EXPECT_EQ(answer_kind(Answer::complete), "complete");
  for (const Answer a : {Answer::start_mission, Answer::choice, Answer::trust_report, Answer::last_trust_report}) {
    EXPECT_EQ(answer_kind(a, 1), "") << transition(a).name;  // rows of their own: missions, trials
  }
}

TEST(Protocol, EndpointsFillTheirPathParameters) {
  EXPECT_EQ(path(Endpoint::enroll, 0, 0, "exp2"), "/api/studies/exp2/enroll");
  EXPECT_EQ(path(Endpoint::choice, 2, 17), "/api/missions/2/sites/17/choice");
  EXPECT_EQ(path(Endpoint::site, 3, 40), "/api/missions/3/sites/40");
  EXPECT_EQ(path(Endpoint::questionnaire, 1), "/api/missions/1/questionnaire");
  EXPECT_EQ(path(Endpoint::consent), "/api/consent");
  std::set<std::string> names, routes;
  for (const auto& e : kEndpoints) {
    EXPECT_TRUE(names.insert(std::string(e.name)).second) << e.name;
    EXPECT_TRUE(routes.insert(std::string(e.method) + " " + std::string(e.pattern)).second) << e.pattern;
    EXPECT_TRUE(e.method == "GET" || e.method == "POST") << e.name;
    EXPECT_EQ(e.pattern.substr(0, 5), "/api/") << e.name;
  }
}

TEST(Protocol, EveryAnsweredStepHasAPostEndpointItsPlacementAndItsEvent) {
  std::set<std::string> events;
  for (const auto& s : kSteps) {
    if (s.final) {
      EXPECT_FALSE(s.answered_by.has_value()) << s.name;
      continue;
    }
    ASSERT_TRUE(s.answered_by.has_value()) << s.name;
    EXPECT_EQ(info(*s.answered_by).method, "POST") << s.name;
    EXPECT_FALSE(s.event.empty()) << s.name;
    EXPECT_TRUE(events.insert(std::string(s.event)).second) << s.event;
    // A placement is one of the study's (docs/questionnaires.md), and each is shown at one step.
    if (!s.placement.empty()) {
      EXPECT_TRUE(tava::study::placement_from_string(s.placement).has_value()) << s.name;
    }
  }
  std::set<std::string> placements;
  for (const auto& s : kSteps) {
    if (!s.placement.empty()) {
      EXPECT_TRUE(placements.insert(std::string(s.placement)).second) << s.placement;
    }
  }
  EXPECT_EQ(placements, (std::set<std::string>{"pre-experiment", "pre-mission", "post-mission", "end"}));
  EXPECT_EQ(info(Step::site).event, "choice");
  EXPECT_EQ(info(Step::debrief).event, "complete");
}

TEST(Protocol, RecruitmentKeysAreTheStoredNamesWithTheirPlatforms) {
  std::vector<std::string> names;
  for (const auto& k : kRecruitmentKeys) {
    names.emplace_back(k.name);
    EXPECT_EQ(recruitment_key_from_string(k.name), k.key);
  }
  EXPECT_EQ(names,
            (std::vector<std::string>{"PROLIFIC_PID", "STUDY_ID", "SESSION_ID", "workerId", "assignmentId", "hitId"}));
  EXPECT_FALSE(recruitment_key_from_string("prolific_pid").has_value());
  // Each platform: one participant id, one session id.
  for (const std::string_view platform : {"prolific", "mturk"}) {
    int ids = 0, sessions = 0;
    for (const auto& k : kRecruitmentKeys) {
      if (k.platform != platform) continue;
      ids += k.role == RecruitmentRole::participant, sessions += k.role == RecruitmentRole::session;
    }
    EXPECT_EQ(ids, 1) << platform;
    EXPECT_EQ(sessions, 1) << platform;
  }
  EXPECT_EQ(info(RecruitmentKey::prolific_pid).canonical, Case::lower);
  EXPECT_EQ(info(RecruitmentKey::worker_id).canonical, Case::upper);
}

TEST(Protocol, ErrorCodesAreUniqueWithAnErrorStatus) {
  std::set<std::string> names;
  for (const auto& c : kErrorCodes) {
    EXPECT_TRUE(names.insert(std::string(c.name)).second) << c.name;
    EXPECT_GE(c.status, 400) << c.name;
    EXPECT_LT(c.status, 600) << c.name;
  }
  EXPECT_EQ(info(ErrorCode::too_early).status, 409);
  EXPECT_EQ(to_string(ErrorCode::rate_limited), "rate_limited");
  EXPECT_EQ(info(ErrorCode::study_full).status, 503);
}

// The participant protocol's table (libs/server protocol.hpp) on its own: the step names (what the API sends
// and databases hold: they may never change), every allowed transition with the mission and site it leads to,
// that every other (step, answer) pair is refused, and the kinds the once-only answers are stored under.
#include "tava/server/protocol.hpp"

#include <gtest/gtest.h>

#include <set>

using namespace tava::server;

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

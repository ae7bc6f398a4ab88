// The expected duration of a study from its own definition, the consent's stated minutes, the warnings before a
// real study, and the [testbed] keys for contact, institution, ethics approval and completion code (issue 23).
#include "tava/study/duration.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tava/core/error.hpp"
#include "tava/study/study.hpp"

using namespace tava::study;

namespace {

// A study whose every term is set by hand: 10 sites, 2 missions, waits 1 s (alone) and 11 s (robot), no texts
// to read, no questionnaires but 4 post-mission items, one comprehension question.
Study known() {
  Study s = preset("exp2");
  s.sites = 10, s.layout.sites = 10;
  s.strategies.resize(2);
  s.latin_square = {{0, 1}, {1, 0}};
  s.layout_seeds.resize(2);
  s.testbed.search_wait_s = 1.0, s.testbed.deploy_wait_s = 10.0;
  s.testbed.consent_text = s.testbed.instructions_text = s.testbed.debrief_text = "";
  s.testbed.comprehension.resize(1);
  std::vector<Questionnaire> kept;
  for (auto q : s.questionnaires) {
    if (q.placement != Placement::post_mission) continue;
    q.items.resize(std::min<std::size_t>(q.items.size(), 2));
    kept.push_back(q);
    if (kept.size() == 2) break;
  }
  s.questionnaires = kept;
  return s;
}

}  // namespace

TEST(Duration, EveryTermByHand) {
  const Study s = known();
  const Duration d = expected_duration(s, {0.5, 0.5});
  // practice site 9 s + its longest wait 11 s + one comprehension question 15 s
  EXPECT_DOUBLE_EQ(d.before_s, 9.0 + 11.0 + 15.0);
  // waits: 10 sites × (0.5 × 1 + 0.5 × 11) = 60 s; mission: 20 + 10 × 9 + 60 + 4 items × 7.5
  EXPECT_DOUBLE_EQ(d.waits_s, 60.0);
  EXPECT_DOUBLE_EQ(d.mission_s, 20.0 + 90.0 + 60.0 + 30.0);
  EXPECT_DOUBLE_EQ(d.after_s, 0.0);
  EXPECT_DOUBLE_EQ(d.total_s(2), 35.0 + 2 * 200.0);
  // only the robot: 10 × 11 s of waits
  EXPECT_DOUBLE_EQ(expected_duration(s, {0.0, 1.0}).waits_s, 110.0);
  EXPECT_THROW(expected_duration(s, {1.0}), tava::InvalidInput);
}

TEST(Duration, TextsAreReadAt200WordsAMinute) {
  Study s = known();
  std::string words;
  for (int i = 0; i < 400; ++i) words += "<b>word</b> ";
  s.testbed.consent_text = words;  // 400 words, the tags are none: 2 min
  EXPECT_DOUBLE_EQ(expected_duration(s, {1.0, 0.0}).before_s, 120.0 + 35.0);
}

TEST(Duration, TheStatedMinutes) {
  EXPECT_EQ(stated_minutes("It takes about 30 minutes in all."), 30);
  EXPECT_EQ(stated_minutes("3 missions, about 45 min"), 45);
  EXPECT_EQ(stated_minutes("120minutes"), 120);
  EXPECT_EQ(stated_minutes("3 missions of 40 sites"), std::nullopt);
  EXPECT_EQ(stated_minutes(""), std::nullopt);
}

// exp2's consent states about 50 minutes, within a fifth of what its definition needs: no duration warning. Said
// to be 30, far less than it needs: a warning, and the empty contact and ethics approval too; a study that fills
// them and states the right duration gets none.
TEST(Duration, WarningsBeforeARealStudy) {
  Study s = preset("exp2");
  const Duration d = expected_duration(s, {0.5, 0.5});
  EXPECT_GT(d.total_s(3) / 60.0, 40.0);
  EXPECT_EQ(study_warnings(s, d).size(), 3u) << "the preset's consent states its duration";
  s.testbed.consent_text = "You will play three short search missions in your browser (about 30 minutes).";
  const auto w = study_warnings(s, d);
  ASSERT_EQ(w.size(), 4u);
  EXPECT_NE(w[0].find("contact"), std::string::npos);
  EXPECT_NE(w[1].find("ethics_approval"), std::string::npos);
  EXPECT_NE(w[2].find("completion_code is empty"), std::string::npos) << "the presets' placeholder: " << w[2];
  EXPECT_NE(w[3].find("about 30 minutes"), std::string::npos) << w[3];
  s.testbed.contact = "lab@example.org", s.testbed.ethics_approval = "ERB 2026-17";
  s.testbed.completion_code = "C1A2B3";
  const int minutes = static_cast<int>(std::lround(d.total_s(3) / 60.0));
  s.testbed.consent_text = "It takes about " + std::to_string(minutes) + " minutes.";
  EXPECT_TRUE(study_warnings(s, d).empty());
  // A completion URL that takes the code: the screened-out participants need their own.
  s.testbed.completion_url = "https://app.prolific.com/submissions/complete?cc={completion_code}";
  const auto screened = study_warnings(s, d);
  ASSERT_EQ(screened.size(), 1u);
  EXPECT_NE(screened[0].find("screened_out_code is empty"), std::string::npos) << screened[0];
  s.testbed.screened_out_code = "SCREEN1";
  EXPECT_TRUE(study_warnings(s, d).empty());
}

TEST(Testbed, TheCompletionCodeGoesIntoTheCompletionUrl) {
  Study s = preset("exp2");
  s.testbed.completion_url = "https://app.prolific.com/submissions/complete?cc={completion_code}";
  s.testbed.completion_code = "C1A2B3";
  EXPECT_EQ(s.testbed.completion_link(), "https://app.prolific.com/submissions/complete?cc=C1A2B3");
  s.testbed.completion_url = "https://example.org/done";
  EXPECT_EQ(s.testbed.completion_link(), "https://example.org/done");
  EXPECT_NO_THROW(s.validate());
  s.testbed.completion_code = "C1 A2";
  try {
    s.validate();
    FAIL() << "a completion code with a space was accepted";
  } catch (const tava::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("testbed.completion_code"), std::string::npos) << e.what();
  }
}

// The keys are read and written by the study file; empty ones leave the stored definition as it was.
TEST(Testbed, ContactInstitutionEthicsAndCodeKeys) {
  const Study plain = preset("exp2");
  Study s = plain;
  s.testbed.contact = "lab@example.org", s.testbed.institution = "TU Delft";
  s.testbed.ethics_approval = "HREC 4321", s.testbed.completion_code = "XYZ-9";
  const Study back = parse_study(to_toml(s), "test");
  EXPECT_EQ(back.testbed.contact, "lab@example.org");
  EXPECT_EQ(back.testbed.institution, "TU Delft");
  EXPECT_EQ(back.testbed.ethics_approval, "HREC 4321");
  EXPECT_EQ(back.testbed.completion_code, "XYZ-9");
  EXPECT_EQ(to_toml(plain, false).find("contact"), std::string::npos) << "empty: not in the stored definition";
  EXPECT_NE(to_toml(s, false).find("contact = \"lab@example.org\""), std::string::npos);
}

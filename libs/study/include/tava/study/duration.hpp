// How long a participant needs for a study, from the study's own definition (issue 23; docs/api.md, "Before a
// real study"): the texts read at 200 words a minute, 7.5 s per questionnaire item, 15 s per
// comprehension question, 9 s per site to read, choose and report trust, and the real waits of the actions
// chosen, in the shares the caller gives (a simulated population's, `tava serve` and `tava simulate
// --print-study`). The consent's stated duration ("about 30 minutes") is checked against it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tava/study/study.hpp"

namespace tava::study {

inline constexpr double kWordsPerMinute = 200.0;
inline constexpr double kSecondsPerItem = 7.5;
inline constexpr double kSecondsPerComprehensionQuestion = 15.0;
inline constexpr double kSecondsPerSite = 9.0;
inline constexpr double kSecondsPerMissionStart = 20.0;  // the preference and the pre-mission trust report

struct Duration {
  double before_s = 0.0;   // consent, pre-experiment questionnaires, instructions, practice, comprehension
  double mission_s = 0.0;  // one mission: its start, N sites (reading and waits), its questionnaires
  double waits_s = 0.0;    // of which the real waits of one mission
  double after_s = 0.0;    // the end questionnaires and the debrief
  [[nodiscard]] double total_s(int missions) const { return before_s + missions * mission_s + after_s; }
};

// `action_shares`: how often each of the task's actions is chosen (summing to 1; one per action).
// InvalidInput when the shares do not match the task.
Duration expected_duration(const Study& study, const std::vector<double>& action_shares);
// The minutes a text states ("about 30 minutes", "45 min"), the first such number; none if it states none.
std::optional<int> stated_minutes(const std::string& text);
// What a researcher should fix before a real study: an empty [testbed] contact or ethics_approval, and a
// consent text (the study's, else the page's default of 45 minutes) stating a duration more than 20 % away
// from the expected one. One line each, without a trailing newline.
std::vector<std::string> study_warnings(const Study& study, const Duration& expected);

}  // namespace tava::study

#include "tava/study/duration.hpp"

#include <cctype>
#include <cmath>

#include "tava/core/error.hpp"

namespace tava::study {

namespace {

// Words of a text (HTML tags and entities are not words).
double words(const std::string& text) {
  double n = 0;
  bool in_word = false, in_tag = false;
  for (const unsigned char c : text) {
    if (c == '<') in_tag = true;
    if (!in_tag && std::isalnum(c) != 0) {
      if (!in_word) ++n;
      in_word = true;
    } else if (!in_tag) {
      in_word = false;
    }
    if (c == '>') in_tag = false, in_word = false;
  }
  return n;
}
double reading_s(const std::string& text) {
  return 60.0 * words(text) / kWordsPerMinute;
}
double items_s(const Study& study, Placement placement) {
  double n = 0;
  for (const auto* q : study.questionnaires_at(placement)) n += static_cast<double>(q->items.size());
  return n * kSecondsPerItem;
}

// The page's default consent states 45 minutes (web/participant/texts.js) when the study gives none.
constexpr int kDefaultConsentMinutes = 45;

}  // namespace

Duration expected_duration(const Study& study, const std::vector<double>& action_shares) {
  const Task task = study.task();
  if (action_shares.size() != task.actions.size()) {
    throw InvalidInput("expected duration: " + std::to_string(action_shares.size()) + " action shares for " +
                       std::to_string(task.actions.size()) + " actions");
  }
  double wait_per_site = 0.0, longest = 0.0;
  for (std::size_t a = 0; a < task.actions.size(); ++a) {
    wait_per_site += action_shares[a] * task.actions[a].wait_s;
    longest = std::max(longest, task.actions[a].wait_s);
  }
  const Testbed& tb = study.testbed;
  Duration d;
  d.before_s = reading_s(tb.consent_text) + items_s(study, Placement::pre_experiment) +
               reading_s(tb.instructions_text) + kSecondsPerSite + longest +
               kSecondsPerComprehensionQuestion * static_cast<double>(tb.comprehension.size());
  d.waits_s = study.sites * wait_per_site;
  d.mission_s = kSecondsPerMissionStart + items_s(study, Placement::pre_mission) + study.sites * kSecondsPerSite +
                d.waits_s + items_s(study, Placement::post_mission);
  d.after_s = items_s(study, Placement::end) + reading_s(tb.debrief_text);
  return d;
}

std::optional<int> stated_minutes(const std::string& text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (std::isdigit(static_cast<unsigned char>(text[i])) == 0 ||
        (i > 0 && std::isdigit(static_cast<unsigned char>(text[i - 1])) != 0))
      continue;
    std::size_t j = i;
    int value = 0;
    while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j])) != 0 && value < 100000)
      value = value * 10 + (text[j++] - '0');
    while (j < text.size() && text[j] == ' ') ++j;
    if (text.compare(j, 3, "min") == 0) return value;
  }
  return std::nullopt;
}

std::vector<std::string> study_warnings(const Study& study, const Duration& expected) {
  std::vector<std::string> out;
  const Testbed& tb = study.testbed;
  if (tb.contact.empty())
    out.emplace_back("[testbed] contact is empty: participants see no contact for questions or withdrawal");
  if (tb.ethics_approval.empty())
    out.emplace_back("[testbed] ethics_approval is empty: the consent names no ethics approval");
  if (tb.completion_code.empty())
    out.emplace_back(
        "[testbed] completion_code is empty: participants who finish are shown no completion code (set the "
        "recruitment platform's, e.g. Prolific's)");
  if (tb.completion_url.find("{completion_code}") != std::string::npos && tb.screened_out_code.empty())
    out.emplace_back(
        "[testbed] screened_out_code is empty: participants who decline the consent are not sent to "
        "completion_url (set the platform's code for screened-out participants)");
  const int minutes = static_cast<int>(std::lround(expected.total_s(study.missions()) / 60.0));
  const std::optional<int> stated =
      tb.consent_text.empty() ? std::optional(kDefaultConsentMinutes) : stated_minutes(tb.consent_text);
  if (stated && std::abs(*stated - minutes) > 0.2 * minutes) {
    out.emplace_back("the consent " + std::string(tb.consent_text.empty() ? "(the page's default) " : "") +
                     "states about " + std::to_string(*stated) + " minutes; the study's definition needs about " +
                     std::to_string(minutes) + " (docs/api.md, \"Before a real study\")");
  }
  return out;
}

}  // namespace tava::study

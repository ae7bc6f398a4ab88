// The participant protocol, once: the steps a participant goes through (`Step`, with the names the API sends
// and the database stores), and the one transition table that says which answer moves which step to which
// (and how the mission and site change). The service checks every answer against it and takes the next step
// from it; the stores persist the step's name without knowing what it means; the pages get the step list from
// GET /api/state (`steps`); the load tester predicts the server's replies with it.
//
// Header only (constexpr), so the load tester (which does not link the server) uses the same table.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace tava::server {

// docs/api.md, Participant flow. The order is the order of kSteps below.
enum class Step {
  consent,
  declined,
  demographics,
  instructions,
  mission_start,
  site,
  trust,
  questionnaire,
  debrief,
  done
};

// What a step belongs to: before the missions, a mission, after the missions, or out of the study (declined).
enum class Phase { before, mission, after, out };

struct StepInfo {
  Step step;
  std::string_view name;  // on the wire and in the database (participants.step): never rename one
  Phase phase;
  bool final;       // no answer moves a participant on from it
  bool holds_slot;  // a participant at it counts in the Latin square and towards max_participants
};

inline constexpr std::array<StepInfo, 10> kSteps{{
    {Step::consent, "consent", Phase::before, false, true},
    {Step::declined, "declined", Phase::out, true, false},
    {Step::demographics, "demographics", Phase::before, false, true},
    {Step::instructions, "instructions", Phase::before, false, true},
    {Step::mission_start, "mission_start", Phase::mission, false, true},
    {Step::site, "site", Phase::mission, false, true},
    {Step::trust, "trust", Phase::mission, false, true},
    {Step::questionnaire, "questionnaire", Phase::mission, false, true},
    {Step::debrief, "debrief", Phase::after, false, true},
    {Step::done, "done", Phase::after, true, true},
}};

constexpr const StepInfo& info(Step step) {
  return kSteps[static_cast<std::size_t>(step)];
}
constexpr std::string_view to_string(Step step) {
  return info(step).name;
}
constexpr std::optional<Step> step_from_string(std::string_view name) {
  for (const auto& s : kSteps) {
    if (s.name == name) return s.step;
  }
  return std::nullopt;
}
constexpr std::string_view to_string(Phase phase) {
  switch (phase) {
    case Phase::before:
      return "before";
    case Phase::mission:
      return "mission";
    case Phase::after:
      return "after";
    case Phase::out:
      return "out";
  }
  return "";
}

// Where a participant is: the step, the mission position and the site (1-based; 0 = none).
struct Position {
  Step step = Step::consent;
  int mission = 0;
  int site = 0;
  bool operator==(const Position&) const = default;
};
inline constexpr Position kEnrolled{Step::consent, 0, 0};  // a new participant

// The answers of the participant flow. A call whose answer leads to different steps is one answer per branch
// (the service picks the branch: accepted or not, the mission's last site or not, the last mission or not).
enum class Answer {
  accept_consent,
  decline_consent,
  demographics,
  instructions,  // all comprehension answers correct (wrong ones store nothing and stay)
  start_mission,
  choice,
  trust_report,       // a site before the mission's last
  last_trust_report,  // the mission's last site
  questionnaire,      // a mission before the last
  last_questionnaire,
  complete,
};

// What an answer's call names in its path, which must be where the participant is.
enum class Scope { participant, mission, site };
// How the mission or the site changes: to 0, unchanged, to 1, one more.
enum class Move { none, keep, first, next };

struct Transition {
  Answer answer;
  std::string_view name;  // what refusals call it (followed by the site and mission its call names)
  Step from, to;
  Scope scope;
  Move mission, site;
  // The once-only answer's kind in the store's answers (empty: the answer has rows of its own, missions or
  // trials); with `per_mission` the mission number is appended (questionnaire-1, …).
  std::string_view kind;
  bool per_mission = false;
};

inline constexpr std::array<Transition, 11> kTransitions{{
    {Answer::accept_consent, "consent", Step::consent, Step::demographics, Scope::participant, Move::none, Move::none,
     "consent"},
    {Answer::decline_consent, "consent", Step::consent, Step::declined, Scope::participant, Move::none, Move::none,
     "consent"},
    {Answer::demographics, "demographics", Step::demographics, Step::instructions, Scope::participant, Move::none,
     Move::none, "demographics"},
    {Answer::instructions, "instructions", Step::instructions, Step::mission_start, Scope::participant, Move::first,
     Move::none, "instructions"},
    {Answer::start_mission, "start of mission", Step::mission_start, Step::site, Scope::mission, Move::keep,
     Move::first, ""},
    {Answer::choice, "choice at site", Step::site, Step::trust, Scope::site, Move::keep, Move::keep, ""},
    {Answer::trust_report, "trust report of site", Step::trust, Step::site, Scope::site, Move::keep, Move::next, ""},
    {Answer::last_trust_report, "trust report of site", Step::trust, Step::questionnaire, Scope::site, Move::keep,
     Move::none, ""},
    {Answer::questionnaire, "questionnaire of mission", Step::questionnaire, Step::mission_start, Scope::mission,
     Move::next, Move::none, "questionnaire-", true},
    {Answer::last_questionnaire, "questionnaire of mission", Step::questionnaire, Step::debrief, Scope::mission,
     Move::none, Move::none, "questionnaire-", true},
    {Answer::complete, "completion", Step::debrief, Step::done, Scope::participant, Move::none, Move::none, "complete"},
}};

constexpr const Transition& transition(Answer answer) {
  return kTransitions[static_cast<std::size_t>(answer)];
}

// Whether a participant at `at` may give `answer` for the mission and site its call names (0: none named).
constexpr bool allowed(const Position& at, Answer answer, int mission = 0, int site = 0) {
  const Transition& t = transition(answer);
  if (at.step != t.from) return false;
  if (t.scope != Scope::participant && at.mission != mission) return false;
  if (t.scope == Scope::site && at.site != site) return false;
  return true;
}

// Where the answer moves a participant at `at` (who is allowed to give it).
constexpr Position next(const Position& at, Answer answer) {
  const Transition& t = transition(answer);
  const auto move = [](Move m, int v) {
    switch (m) {
      case Move::none:
        return 0;
      case Move::keep:
        return v;
      case Move::first:
        return 1;
      case Move::next:
        return v + 1;
    }
    return 0;
  };
  return {t.to, move(t.mission, at.mission), move(t.site, at.site)};
}

// The kind under which the store keeps the once-only answer (empty for answers with rows of their own).
inline std::string answer_kind(Answer answer, int mission = 0) {
  const Transition& t = transition(answer);
  std::string kind(t.kind);
  if (t.per_mission) kind += std::to_string(mission);
  return kind;
}

namespace detail {
constexpr bool tables_in_order() {
  for (std::size_t i = 0; i < kSteps.size(); ++i) {
    if (static_cast<std::size_t>(kSteps[i].step) != i) return false;
  }
  for (std::size_t i = 0; i < kTransitions.size(); ++i) {
    if (static_cast<std::size_t>(kTransitions[i].answer) != i) return false;
    if (info(kTransitions[i].from).final) return false;
  }
  return true;
}
static_assert(tables_in_order(), "kSteps and kTransitions are indexed by their enums: keep them in enum order");
}  // namespace detail

}  // namespace tava::server

// The participant protocol as data, once (docs/api.md, Participant flow):
// - `kEndpoints`: the participant API's routes (method, path pattern);
// - `kSteps`: the steps a participant goes through, each with its name (sent by the API, stored by the
//   database), the questionnaire placement it shows, the endpoint that answers it, the kind its once-only
//   answer is stored under and the event the events stream logs for it;
// - `kTransitions`: the next-step rule — which answer moves which step to which, and how the mission and the
//   site change;
// - `kRecruitmentKeys`, `kErrorCodes`: the recruitment ids an enrolment takes and the error codes of replies.
// The service checks every answer against it and routes from it, the load tester predicts the server's replies
// with it, the pages get it from GET /api/state (`steps`, `placements`, `endpoints`, `recruitment_keys`,
// `error_codes`); the stores persist names without knowing what they mean.
//
// Header only (constexpr): the load tester, which does not link the server, uses the same tables.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace tava::protocol {

// ---- endpoints ------------------------------------------------------------------------------------------

// The participant API. Path parameters: ":study" (the study id), ":m" (mission, 1-based), ":i" (site, 1-based).
enum class Endpoint {
  health,
  enroll,
  state,
  events,
  consent,
  demographics,
  instructions,
  mission_start,
  site,
  choice,
  trust,
  questionnaire,
  complete
};

struct EndpointInfo {
  Endpoint endpoint;
  std::string_view name;  // what the load tester's latencies and /api/state's `endpoints` call it
  std::string_view method, pattern;
};

inline constexpr std::array<EndpointInfo, 13> kEndpoints{{
    {Endpoint::health, "health", "GET", "/api/health"},
    {Endpoint::enroll, "enroll", "POST", "/api/studies/:study/enroll"},
    {Endpoint::state, "state", "GET", "/api/state"},
    {Endpoint::events, "events", "POST", "/api/events"},
    {Endpoint::consent, "consent", "POST", "/api/consent"},
    {Endpoint::demographics, "demographics", "POST", "/api/demographics"},
    {Endpoint::instructions, "instructions", "POST", "/api/instructions"},
    {Endpoint::mission_start, "mission_start", "POST", "/api/missions/:m/start"},
    {Endpoint::site, "prompt", "GET", "/api/missions/:m/sites/:i"},
    {Endpoint::choice, "choice", "POST", "/api/missions/:m/sites/:i/choice"},
    {Endpoint::trust, "trust", "POST", "/api/missions/:m/sites/:i/trust"},
    {Endpoint::questionnaire, "questionnaire", "POST", "/api/missions/:m/questionnaire"},
    {Endpoint::complete, "complete", "POST", "/api/complete"},
}};

constexpr const EndpointInfo& info(Endpoint endpoint) {
  return kEndpoints[static_cast<std::size_t>(endpoint)];
}

// The endpoint's path with its parameters filled in (":study", ":m", ":i").
inline std::string path(Endpoint endpoint, int mission = 0, int site = 0, std::string_view study = {}) {
  const std::string_view pattern = info(endpoint).pattern;
  std::string out;
  std::size_t at = 0;
  while (at < pattern.size()) {
    const std::size_t end = std::min(pattern.find('/', at + 1), pattern.size());
    const std::string_view part = pattern.substr(at, end - at);  // "/segment"
    if (part == "/:study")
      out.append("/").append(study);
    else if (part == "/:m")
      out.append("/").append(std::to_string(mission));
    else if (part == "/:i")
      out.append("/").append(std::to_string(site));
    else
      out.append(part);
    at = end;
  }
  return out;
}

// ---- answer kinds ---------------------------------------------------------------------------------------

// The kinds under which the store keeps the once-only answers (table `answers`); `none`: the step's answer has
// rows of its own (missions, trials).
enum class AnswerKind { none, consent, demographics, instructions, questionnaire, complete };

struct AnswerKindInfo {
  AnswerKind kind;
  std::string_view name;  // stored: never rename one
  bool per_mission;       // the mission number is appended (questionnaire-1, …)
};

inline constexpr std::array<AnswerKindInfo, 6> kAnswerKinds{{
    {AnswerKind::none, "", false},
    {AnswerKind::consent, "consent", false},
    {AnswerKind::demographics, "demographics", false},
    {AnswerKind::instructions, "instructions", false},
    {AnswerKind::questionnaire, "questionnaire-", true},
    {AnswerKind::complete, "complete", false},
}};

constexpr const AnswerKindInfo& info(AnswerKind kind) {
  return kAnswerKinds[static_cast<std::size_t>(kind)];
}

// ---- steps ----------------------------------------------------------------------------------------------

// The order is the order of kSteps below.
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
  // The questionnaires the step's answer carries: a placement of docs/questionnaires.md ("": none).
  std::string_view placement;
  std::optional<Endpoint> answered_by;  // none: a final step
  AnswerKind kind;
  // The events stream's record of the step's answer: an `answer` event whose detail.answer is this name, or for
  // the choice and the trust report the event of that name.
  std::string_view event;
};

inline constexpr std::array<StepInfo, 10> kSteps{{
    {Step::consent, "consent", Phase::before, false, true, "", Endpoint::consent, AnswerKind::consent, "consent"},
    {Step::declined, "declined", Phase::out, true, false, "", std::nullopt, AnswerKind::none, ""},
    {Step::demographics, "demographics", Phase::before, false, true, "pre-experiment", Endpoint::demographics,
     AnswerKind::demographics, "demographics"},
    {Step::instructions, "instructions", Phase::before, false, true, "", Endpoint::instructions,
     AnswerKind::instructions, "instructions"},
    {Step::mission_start, "mission_start", Phase::mission, false, true, "pre-mission", Endpoint::mission_start,
     AnswerKind::none, "mission_start"},
    {Step::site, "site", Phase::mission, false, true, "", Endpoint::choice, AnswerKind::none, "choice"},
    {Step::trust, "trust", Phase::mission, false, true, "", Endpoint::trust, AnswerKind::none, "trust"},
    {Step::questionnaire, "questionnaire", Phase::mission, false, true, "post-mission", Endpoint::questionnaire,
     AnswerKind::questionnaire, "questionnaire"},
    {Step::debrief, "debrief", Phase::after, false, true, "end", Endpoint::complete, AnswerKind::complete, "complete"},
    {Step::done, "done", Phase::after, true, true, "", std::nullopt, AnswerKind::none, ""},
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

// ---- transitions ----------------------------------------------------------------------------------------

// The answers of the participant flow. A call whose answer leads to different steps is one answer per branch
// (the service picks the branch: accepted or not, the mission's last site or not, the last mission or not).
enum class Answer {
  accept_consent,
  decline_consent,
  demographics,
  instructions,  // all comprehension answers correct (wrong ones store nothing and stay)
  screen_out,    // wrong comprehension answers at the last attempt of [testbed] comprehension_attempts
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
};

inline constexpr std::array<Transition, 12> kTransitions{{
    {Answer::accept_consent, "consent", Step::consent, Step::demographics, Scope::participant, Move::none, Move::none},
    {Answer::decline_consent, "consent", Step::consent, Step::declined, Scope::participant, Move::none, Move::none},
    {Answer::demographics, "demographics", Step::demographics, Step::instructions, Scope::participant, Move::none,
     Move::none},
    {Answer::instructions, "instructions", Step::instructions, Step::mission_start, Scope::participant, Move::first,
     Move::none},
    {Answer::screen_out, "instructions", Step::instructions, Step::declined, Scope::participant, Move::none,
     Move::none},
    {Answer::start_mission, "start of mission", Step::mission_start, Step::site, Scope::mission, Move::keep,
     Move::first},
    {Answer::choice, "choice at site", Step::site, Step::trust, Scope::site, Move::keep, Move::keep},
    {Answer::trust_report, "trust report of site", Step::trust, Step::site, Scope::site, Move::keep, Move::next},
    {Answer::last_trust_report, "trust report of site", Step::trust, Step::questionnaire, Scope::site, Move::keep,
     Move::none},
    {Answer::questionnaire, "questionnaire of mission", Step::questionnaire, Step::mission_start, Scope::mission,
     Move::next, Move::none},
    {Answer::last_questionnaire, "questionnaire of mission", Step::questionnaire, Step::debrief, Scope::mission,
     Move::none, Move::none},
    {Answer::complete, "completion", Step::debrief, Step::done, Scope::participant, Move::none, Move::none},
}};

constexpr const Transition& transition(Answer answer) {
  return kTransitions[static_cast<std::size_t>(answer)];
}
// The step an answer answers.
constexpr const StepInfo& answered(Answer answer) {
  return info(transition(answer).from);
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
  const AnswerKindInfo& k = info(answered(answer).kind);
  std::string kind(k.name);
  if (k.per_mission) kind += std::to_string(mission);
  return kind;
}

// ---- recruitment keys -----------------------------------------------------------------------------------

// The recruitment ids an enrolment takes (body.recruitment; the study link's query parameters).
enum class RecruitmentKey { prolific_pid, study_id, session_id, worker_id, assignment_id, hit_id };
// What a key is on its platform: the participant's id, the study's, the submission's (the session resumed).
enum class RecruitmentRole { participant, study, session };
// The canonical case of a participant id (recruitment ids are compared case-folded).
enum class Case { as_given, lower, upper };

struct RecruitmentKeyInfo {
  RecruitmentKey key;
  std::string_view name;      // on the wire and stored (participants.recruitment): never rename one
  std::string_view platform;  // participants.csv's recruitment_platform
  RecruitmentRole role;
  Case canonical;
};

// In the order a participant's platform is looked for: the first platform with its participant id given wins.
inline constexpr std::array<RecruitmentKeyInfo, 6> kRecruitmentKeys{{
    {RecruitmentKey::prolific_pid, "PROLIFIC_PID", "prolific", RecruitmentRole::participant, Case::lower},
    {RecruitmentKey::study_id, "STUDY_ID", "prolific", RecruitmentRole::study, Case::as_given},
    {RecruitmentKey::session_id, "SESSION_ID", "prolific", RecruitmentRole::session, Case::as_given},
    {RecruitmentKey::worker_id, "workerId", "mturk", RecruitmentRole::participant, Case::upper},
    {RecruitmentKey::assignment_id, "assignmentId", "mturk", RecruitmentRole::session, Case::as_given},
    {RecruitmentKey::hit_id, "hitId", "mturk", RecruitmentRole::study, Case::as_given},
}};

constexpr const RecruitmentKeyInfo& info(RecruitmentKey key) {
  return kRecruitmentKeys[static_cast<std::size_t>(key)];
}
constexpr std::string_view to_string(RecruitmentKey key) {
  return info(key).name;
}
constexpr std::optional<RecruitmentKey> recruitment_key_from_string(std::string_view name) {
  for (const auto& k : kRecruitmentKeys) {
    if (k.name == name) return k.key;
  }
  return std::nullopt;
}

// ---- error codes ----------------------------------------------------------------------------------------

// The `code` of an error reply ({"error": "<what was wrong>", "code": "<name>"}), with its HTTP status.
enum class ErrorCode {
  invalid_input,
  unauthorized,   // no or unknown token (or agent key, or a revoked one)
  forbidden,      // a valid token of someone else; an unknown or revoked pilot link
  limit_reached,  // an agent key that has made all the agents it may
  not_found,      // unknown study, participant, agent, mission, site or endpoint
  method_not_allowed,
  timeout,    // the request did not arrive in time
  timed_out,  // the participant was silent longer than the study's [testbed] timeout_min: their place is freed
  too_large,  // more than the server keeps or reads (a participant's events, a body, a request line: 414)
  unsupported_media_type,
  out_of_order,       // an answer for another step / site than the current one
  already_completed,  // a recruitment id that finished the study
  already_enrolled,   // a recruitment id taking part, sent without its platform session id or token
  too_early,          // an answer during the real wait of the site's chosen action (ms_left: what is left)
  other_tab,          // an answer from a page load (Tava-Tab) that is no longer the participant's newest
  unavailable,        // e.g. the report cannot be computed from the data so far
  rate_limited,       // the client's enrolment rate limit or admin lock-out (Retry-After)
  internal,
  store_unavailable,  // the database did not take the answer
  study_full,         // the study has its max_participants
  busy,               // too many open connections
  study_not_open,     // enrolment in a draft study, or in a pilot without a pilot link (docs/api.md, "Studies")
  study_paused,       // enrolment of a new participant in a paused study
  study_closed,       // any participant write in a closed study (read-only)
};

struct ErrorCodeInfo {
  ErrorCode code;
  std::string_view name;  // the reply's `code`: never rename one
  int status;             // its HTTP status
};

inline constexpr std::array<ErrorCodeInfo, 24> kErrorCodes{{
    {ErrorCode::invalid_input, "invalid_input", 400},
    {ErrorCode::unauthorized, "unauthorized", 401},
    {ErrorCode::forbidden, "forbidden", 403},
    {ErrorCode::limit_reached, "limit_reached", 403},
    {ErrorCode::not_found, "not_found", 404},
    {ErrorCode::method_not_allowed, "method_not_allowed", 405},
    {ErrorCode::timeout, "timeout", 408},
    {ErrorCode::timed_out, "timed_out", 410},
    {ErrorCode::too_large, "too_large", 413},
    {ErrorCode::unsupported_media_type, "unsupported_media_type", 415},
    {ErrorCode::out_of_order, "out_of_order", 409},
    {ErrorCode::already_completed, "already_completed", 409},
    {ErrorCode::already_enrolled, "already_enrolled", 409},
    {ErrorCode::too_early, "too_early", 409},
    {ErrorCode::other_tab, "other_tab", 409},
    {ErrorCode::unavailable, "unavailable", 422},
    {ErrorCode::rate_limited, "rate_limited", 429},
    {ErrorCode::internal, "internal", 500},
    {ErrorCode::store_unavailable, "store_unavailable", 503},
    {ErrorCode::study_full, "study_full", 503},
    {ErrorCode::busy, "busy", 503},
    {ErrorCode::study_not_open, "study_not_open", 403},
    {ErrorCode::study_paused, "study_paused", 503},
    {ErrorCode::study_closed, "study_closed", 410},
}};

constexpr const ErrorCodeInfo& info(ErrorCode code) {
  return kErrorCodes[static_cast<std::size_t>(code)];
}
constexpr std::string_view to_string(ErrorCode code) {
  return info(code).name;
}

namespace detail {
template <class Table, class Get>
constexpr bool in_enum_order(const Table& table, Get get) {
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (static_cast<std::size_t>(get(table[i])) != i) return false;
  }
  return true;
}
constexpr bool tables_in_order() {
  for (const auto& t : kTransitions) {
    if (info(t.from).final) return false;
  }
  for (const auto& s : kSteps) {
    if (s.final == s.answered_by.has_value()) return false;  // every step but the final ones is answered
  }
  return in_enum_order(kEndpoints, [](const auto& e) { return e.endpoint; }) &&
         in_enum_order(kAnswerKinds, [](const auto& k) { return k.kind; }) &&
         in_enum_order(kSteps, [](const auto& s) { return s.step; }) &&
         in_enum_order(kTransitions, [](const auto& t) { return t.answer; }) &&
         in_enum_order(kRecruitmentKeys, [](const auto& k) { return k.key; }) &&
         in_enum_order(kErrorCodes, [](const auto& c) { return c.code; });
}
static_assert(tables_in_order(), "the tables are indexed by their enums: keep them in enum order");
}  // namespace detail

}  // namespace tava::protocol

#include "tava/server/participants.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <tuple>

#include "tava/server/encode.hpp"
#include "tava/server/questionnaires.hpp"
#include "tava/study/dataset.hpp"
#include "utc_time.hpp"

namespace tava::server {

Position position_of(const store::ParticipantRecord& p) {
  const auto step = step_from_string(p.progress.step);
  if (!step) throw store::StoreError("participant " + p.id + ": stored at an unknown step '" + p.progress.step + "'");
  return {*step, p.progress.mission, p.progress.site};
}

Json parse_or_empty(const std::string& text) {
  return text.empty() ? Json::object() : Json::parse(text);
}

std::map<std::string, std::string> recruitment_of(const store::ParticipantRecord& p) {
  std::map<std::string, std::string> out;
  const Json ids = parse_or_empty(p.recruitment);
  for (const auto& [k, v] : ids.items()) {
    if (v.is_string()) out[k] = v.get<std::string>();
  }
  return out;
}

store::TimeOutRule time_out_rule(const study::Study& study, std::int64_t now_ms) {
  store::TimeOutRule rule;
  for (const auto& s : kSteps) {
    if (s.holds_slot && !s.final) rule.steps.emplace_back(s.name);
  }
  rule.now_ms = now_ms;
  rule.silent_before_ms = now_ms - std::llround(study.testbed.timeout_min * 60000.0);
  return rule;
}

std::string participant_status(const store::ParticipantRecord& p) {
  if (p.timed_out_ms) return "timed_out";
  const Step step = position_of(p).step;
  if (step == Step::declined) return "declined";
  if (step == Step::done) return "completed";
  return "active";
}

ParticipantSummary participant_summary(const study::Experiment& experiment, const store::ParticipantRecord& p) {
  std::vector<std::string> order;
  for (int m = 1; m <= experiment.study().missions(); ++m)
    order.emplace_back(to_string(experiment.strategy(p.latin_row, m)));
  return {p.id,
          recruitment_of(p),
          p.pilot,
          p.excluded,
          position_of(p).step,
          p.progress.mission,
          p.progress.site,
          p.latin_row,
          order,
          p.created_at,
          p.updated_at,
          participant_status(p),
          p.source};
}

void publish_participant(EventHub& events, const study::Experiment& experiment, const store::ParticipantRecord& p,
                         const std::optional<TrialEvent>& trial) {
  events.publish("participant", encode(ParticipantEvent{participant_summary(experiment, p), trial}).dump());
}

namespace {

using store::Progress;

Progress progress_of(const Position& at) {
  return {std::string(to_string(at.step)), at.mission, at.site};
}

// The step names of the participants who hold no Latin-square row (the store counts the others).
std::vector<std::string> free_steps() {
  std::vector<std::string> out;
  for (const auto& s : kSteps) {
    if (!s.holds_slot) out.emplace_back(s.name);
  }
  return out;
}

// What a refusal calls an answer: its name, with the mission and site its call names.
std::string answer_text(Answer answer, int mission, int site) {
  const Transition& t = transition(answer);
  std::string out(t.name);
  if (t.scope == Scope::site) out.append(" ").append(std::to_string(site)).append(" of mission");
  if (t.scope != Scope::participant) out.append(" ").append(std::to_string(mission));
  return out;
}

std::string number_text(double v) {
  std::string out;
  study::append_number(out, v);
  return out;
}

SearchTimes search_times(const SearchThreatCosts& costs) {
  return {costs.search_time_s, costs.search_time_s + costs.deploy_time_s};
}

// Wrong comprehension attempts stored per participant; later ones are answered but not stored.
constexpr int kMaxStoredAttempts = 20;

// Each comprehension answer is one of its question's options (400 otherwise): nothing else is stored.
void check_comprehension_options(const study::Study& study, const std::map<std::string, std::string>& answers) {
  for (const auto& q : study.testbed.comprehension) {
    const auto it = answers.find(q.id);
    if (it == answers.end() || std::find(q.options.begin(), q.options.end(), it->second) != q.options.end()) continue;
    throw InvalidInput("comprehension." + q.id + ": '" + it->second.substr(0, 40) + "' is not one of the question's " +
                       std::to_string(q.options.size()) + " options");
  }
}

// A participant's activity is stored at most this often (ms): a time-out is at least minutes.
constexpr std::int64_t kActivityResolutionMs = 1000;

}  // namespace

long Participants::wait_left(const store::TrialRecord& trial) const {
  if (!trial.wait_ends_ms) return 0;
  return static_cast<long>(std::max<std::int64_t>(0, *trial.wait_ends_ms - options_.now_ms()));
}

Participants::Held Participants::hold(const std::string& token, const Tab& tab) {
  Held h = hold(token);
  if (!tab.id.empty() && tab.id != h.p.tab) {
    store_.add_tab_conflict(h.p.id);
    throw ServiceError(ErrorCode::other_tab,
                       "Tava-Tab: this study continues in another tab (a newer page load of this participant); "
                       "nothing was stored; take over there, or here with GET /api/state?resume=1&take_over=1");
  }
  return h;
}

std::string Participants::open_tab(Held& h, const std::string& event, bool resumed) {
  const std::string tab = random_token().substr(0, 24);
  store_.set_tab(h.p.id, tab);
  h.p.tab = tab;
  Json detail = {{"step", h.p.progress.step}};
  if (h.at.step == Step::trust) {
    for (const auto& t : h.trials) {
      if (t.mission == h.at.mission && t.site == h.at.site) detail["wait_ms_left"] = wait_left(t);
    }
  }
  if (resumed) log_.tab(h.p.id, event, h.at.mission, h.at.site, detail);  // a new participant's first load: none
  return tab;
}

struct Participants::Live {
  int mission = 0;
  std::unique_ptr<Session> session;
  std::vector<SiteRecord> records;
};

Participants::Participants(const study::Experiment& experiment, store::TrialStore& store, const ServiceOptions& options,
                           EventHub& events, Credentials& credentials, int study_version)
    : experiment_(experiment),
      store_(store),
      options_(options),
      events_(events),
      credentials_(credentials),
      task_(experiment.study().task()),
      study_version_(study_version),
      tokens_(store, experiment.study().name),
      log_(store) {
  if (options_.enroll_per_minute > 0) {
    enroll_limiter_ = std::make_unique<RateLimiter>(options_.enroll_per_minute, options_.enroll_burst);
  }
}

Participants::~Participants() = default;

// The calls of one participant run one at a time (their slot's lock); different participants in parallel.
// The record, missions and trials are read (one snapshot) after the lock is taken, so they hold every answer
// acknowledged before.
Participants::Held Participants::hold(const std::string& token) {
  if (token.empty())
    throw ServiceError(ErrorCode::unauthorized, "Authorization: a participant token (Bearer) is required");
  const std::string id = tokens_.find(token);
  if (id.empty()) throw ServiceError(ErrorCode::unauthorized, "Authorization: unknown participant token");
  Held h;
  h.slot = slots_.get(id);
  h.lock = std::unique_lock(h.slot->mutex);
  auto snapshot = store_.snapshot(id);
  if (!snapshot) throw ServiceError(ErrorCode::unauthorized, "Authorization: unknown participant token");
  if (snapshot->participant.study != study().name)
    throw ServiceError(ErrorCode::forbidden, "the token belongs to another study");
  h.p = std::move(snapshot->participant);
  h.at = position_of(h.p);
  // Activity (docs/api.md, "Time-outs"): every request of the participant's token that reaches here; a
  // participant silent past the study's timeout_min is timed out now (the enrolment and the admin page time out
  // the others) and every later request is 410.
  const std::int64_t now = options_.now_ms();
  const store::TimeOutRule rule = time_out_rule(study(), now);
  const bool silent = !h.p.timed_out_ms && !h.p.excluded && h.p.active_ms && *h.p.active_ms < rule.silent_before_ms &&
                      std::find(rule.steps.begin(), rule.steps.end(), h.p.progress.step) != rule.steps.end();
  if (silent && store_.time_out(study().name, rule, h.p.id) > 0) {
    h.p.timed_out_ms = now;
    publish(h.p);
  }
  if (h.p.timed_out_ms) {
    throw ServiceError(ErrorCode::timed_out,
                       "participant " + h.p.id + ": timed out (silent for more than " +
                           format_value(study().testbed.timeout_min) +
                           " min, the study's timeout_min); their place was given to someone else; nothing was "
                           "stored (on Prolific: please return your submission)");
  }
  if (!h.p.active_ms || now - *h.p.active_ms >= kActivityResolutionMs) {
    try {
      store_.set_active(h.p.id, now);
    } catch (const store::StoreError&) {
      // A locked or full database refuses no read: the activity is recorded with the next request.
    }
  }
  h.missions = std::move(snapshot->missions);
  h.trials = std::move(snapshot->trials);
  return h;
}

Position Participants::next_of(const Held& h, Answer answer, int mission, int site) const {
  if (!allowed(h.at, answer, mission, site)) out_of_order(h.p, answer_text(answer, mission, site));
  return next(h.at, answer);
}

void Participants::out_of_order(const store::ParticipantRecord& p, const std::string& wanted) const {
  std::string at = "'" + p.progress.step + "'";
  if (p.progress.mission > 0) at += " of mission " + std::to_string(p.progress.mission);
  if (p.progress.site > 0) at += ", site " + std::to_string(p.progress.site);
  throw ServiceError(ErrorCode::out_of_order, wanted + ": the participant is at step " + at);
}

// Rebuilds the mission's agent by replaying the stored inputs when it is not in memory (restart, eviction).
Participants::Live& Participants::live_mission(Held& h, int mission) {
  auto& slot = h.slot->live;
  const auto& p = h.p;
  const auto& trials = h.trials;
  const auto& missions = h.missions;
  // Other server processes on the same database may have stored answers since: the cached agent is used only
  // while it holds exactly the stored reports of the mission.
  const auto reported = static_cast<std::size_t>(std::count_if(
      trials.begin(), trials.end(), [&](const auto& t) { return t.mission == mission && t.trust_report; }));
  if (slot && slot->mission == mission && slot->records.size() == reported) return *slot;
  slot.reset();
  const auto it = std::find_if(missions.begin(), missions.end(), [&](const auto& m) { return m.position == mission; });
  if (it == missions.end())
    throw ServiceError(ErrorCode::not_found, "mission " + std::to_string(mission) + ": not started");
  auto live = new_live(p, mission, it->preference_weights, it->initial_trust);
  for (const auto& t : trials) {
    if (t.mission != mission) continue;
    live->session->prompt(t.after_scan);
    if (t.trust_report) live->records.push_back(live->session->submit({t.action, t.threat, *t.trust_report}));
  }
  slot = std::move(live);
  return *slot;
}

void Participants::publish(const store::ParticipantRecord& p, const std::optional<TrialEvent>& trial) {
  publish_participant(events_, experiment_, p, trial);
}

store::ParticipantRecord Participants::as_stored(const store::ParticipantRecord& p, const Position& next,
                                                 bool written) {
  if (!written) {  // another server process stored this answer first: what the store holds
    auto now = store_.participant(p.id);
    return now ? *now : p;
  }
  store::ParticipantRecord q = p;
  q.progress = progress_of(next);
  q.updated_at = utc_now();
  return q;
}

// The agent of mission `mission` at its start; its construction validates the values (θ fit to the initial report).
std::unique_ptr<Participants::Live> Participants::new_live(const store::ParticipantRecord& p, int mission,
                                                           const Weights& preference, double initial_trust) const {
  auto live = std::make_unique<Live>();
  live->mission = mission;
  // Humans: the aligned baseline aligns the robot with the participant's stated preference.
  live->session = std::make_unique<Session>(
      experiment_.session_config(experiment_.strategy(p.latin_row, mission), mission, preference), initial_trust);
  return live;
}

Amounts Participants::by_objective(const Weights& weights) const {
  Amounts out;
  for (std::size_t k = 0; k < task_.objectives.size() && k < weights.size(); ++k)
    out.emplace_back(task_.objectives[k].id, weights[k]);
  return out;
}

std::optional<double> Participants::first_of_two(const Weights& weights) const {
  if (task_.num_objectives() != 2 || weights.empty()) return std::nullopt;
  return weights[0];
}

Amounts Participants::world_of(const std::vector<double>& spent) const {
  Amounts out;
  for (std::size_t k = 0; k < task_.objectives.size(); ++k) {
    const auto& o = task_.objectives[k];
    out.emplace_back(o.id, o.display == "clock" ? spent[k] : o.budget - spent[k]);
  }
  return out;
}

// ---- enrolment and state --------------------------------------------------------------------------------

bool Participants::holds(const std::string& token, bool refresh) {
  return !token.empty() && !(refresh ? tokens_.find(token) : tokens_.indexed(token)).empty();
}

EnrollResult Participants::enroll(const std::string& study_name, const EnrollInput& input) {
  if (study_name != study().name)
    throw ServiceError(ErrorCode::not_found,
                       "study '" + study_name + "': not served here (this server runs '" + study().name + "')");
  if (enroll_limiter_) {
    if (const int wait = enroll_limiter_->take(input.client); wait > 0) {
      throw ServiceError(ErrorCode::rate_limited,
                         "enrolment: more than " + format_value(options_.enroll_per_minute) +
                             " enrolments per minute from your address (bursts of " +
                             std::to_string(options_.enroll_burst) + "); try again in " + std::to_string(wait) + " s",
                         wait);
    }
  }
  const auto recruitment = canonical_recruitment(input.recruitment);
  store::NewParticipant np;
  np.study = study().name;
  np.token = random_token();
  if (input.pilot_code) np.credential = credentials_.pilot_link_of(*input.pilot_code);
  np.pilot = np.credential.has_value() || study().testbed.pilot;
  np.progress = progress_of(kEnrolled);
  np.free_steps = free_steps();
  np.study_version = study_version_;
  np.source = input.source;
  np.active_ms = options_.now_ms();
  np.time_out = time_out_rule(study(), *np.active_ms);
  Json stored = Json::object();
  for (const auto& [k, v] : recruitment) stored[k] = v;
  np.recruitment = stored.dump();
  np.recruitment_key = recruitment_key(recruitment);
  const int cap = study().testbed.max_participants;
  const auto choose = [&](const std::vector<int>& counts) {
    // The cap counts what the Latin square counts: participants of the main data that neither declined nor
    // were excluded (excluding a fake participant frees its place).
    if (!np.pilot) {
      long taken = 0;
      for (int c : counts) taken += c;
      if (taken >= cap) {
        throw ServiceError(ErrorCode::study_full,
                           "study '" + study().name + "': is full (" + std::to_string(cap) +
                               " participants, its max_participants); no new participants are taken");
      }
    }
    return least_filled_row(counts);
  };
  const auto result = store_.enroll(np, static_cast<int>(study().latin_square.size()), choose);
  const auto& p = result.participant;
  if (!result.created) {
    if (position_of(p).step == Step::done) {
      throw ServiceError(ErrorCode::already_completed,
                         "recruitment id " + *np.recruitment_key + ": has already completed this study");
    }
    // Resumed only by the browser that holds the participant's token, or with the platform session id of the
    // first enrolment (the same submission reopened); never by the recruitment id alone.
    const bool by_token = !input.token.empty() && tokens_equal(input.token, p.token);
    const std::map<std::string, std::string> first = recruitment_of(p);
    const std::string session = platform_session(recruitment), first_session = platform_session(first);
    const bool by_session = !session.empty() && !first_session.empty() &&
                            recruitment_platform(recruitment) == recruitment_platform(first) &&
                            tokens_equal(session, first_session);
    if (!by_token && !by_session) {
      throw ServiceError(ErrorCode::already_enrolled,
                         "recruitment id " + *np.recruitment_key +
                             ": is already taking part in this study; please continue in the browser where you "
                             "started (the same study link of the recruitment platform resumes it there)");
    }
  }
  tokens_.add(p.token, p.id);
  if (result.created) publish(p);
  Held h = hold(p.token);
  const std::string tab = open_tab(h, "tab_opened", !result.created);
  return {p.token, p.id, position_of(p).step, !result.created, tab};
}

StateResult Participants::state(const std::string& token, bool resumed, bool take_over) {
  Held h = hold(token);
  const auto& p = h.p;
  const auto& tb = study().testbed;
  StateResult out;
  if (resumed) out.tab = open_tab(h, take_over ? "tab_taken_over" : "tab_opened", true);
  for (int m = 1; m <= study().missions(); ++m) out.missions.push_back({m, study().sites, study().layout_seeds[m - 1]});
  TestbedConfig& config = out.config;
  config.consent_text = tb.consent_text, config.instructions_text = tb.instructions_text;
  config.debrief_text = tb.debrief_text;
  for (std::size_t i = 0; i < tb.comprehension.size(); ++i) {
    const auto& q = tb.comprehension[i];
    config.comprehension.push_back({q.id, q.question, comprehension_options(study(), p.id, i)});
  }
  config.sites = study().sites, config.missions = study().missions();
  config.start_health = study().costs.start_health, config.health_loss = study().costs.health_loss;
  config.search_time_s = search_times(study().costs);
  config.trust_slider_step = study().population.slider_step;
  config.robot_ms = std::lround(1000.0 * tb.deploy_wait_s), config.search_ms = std::lround(1000.0 * tb.search_wait_s);
  config.has_completion_url = !tb.completion_url.empty();
  config.contact = tb.contact, config.institution = tb.institution, config.ethics_approval = tb.ethics_approval;
  config.task = task_;
  const Position& pr = h.at;
  if (pr.step == Step::site) {
    Live& live = live_mission(h, pr.mission);
    const double scan = experiment_.layout(pr.mission).after_scan[pr.site - 1];
    out.prompt = prompt_of(pr.mission, pr.site, live.session->prompt(scan), h.trials);
  } else if (pr.step == Step::trust) {
    const auto& trials = h.trials;
    for (const auto& t : trials) {
      if (t.mission == pr.mission && t.site == pr.site)
        out.chosen = ChosenSite{outcome_of(t, trials), t.site, t.after_scan, t.recommendation, t.action, wait_left(t)};
    }
  } else if (pr.step == Step::questionnaire) {
    std::string measures;
    for (const auto& m : h.missions) {
      if (m.position == pr.mission) measures = m.measures;
    }
    if (!measures.empty()) {
      study::MissionRow row;
      study::from_json(Json::parse(measures), row, study::Fields::record, study::Schema(*experiment_.scenario()));
      MissionEnd end{study().sites, 0, {}, row.performance};
      for (std::size_t k = 0; k < task_.objectives.size() && k < row.end_amounts.size(); ++k)
        end.end.emplace_back(task_.objectives[k].id, row.end_amounts[k]);
      for (const auto& t : h.trials) end.threats += t.mission == pr.mission && t.threat == 1 ? 1 : 0;
      out.mission_end = end;
    }
  } else if (pr.step == Step::done || pr.step == Step::declined) {
    out.done = true;
    std::tie(out.redirect_url, out.completion_code) = end_of(pr.step);
    out.screened_out = pr.step == Step::declined && store_.answer(p.id, answer_kind(Answer::instructions));
  }
  if (pr.step == Step::site || pr.step == Step::trust) {
    // Where the trust slider starts: the mission's last report (its initial report before the first site), so
    // a participant resuming on another device sees the slider where they left it.
    std::optional<double> last;
    for (const auto& m : h.missions) {
      if (m.position == pr.mission) last = m.initial_trust;
    }
    for (const auto& t : h.trials) {  // by site
      if (t.mission == pr.mission && t.trust_report) last = *t.trust_report;
    }
    out.last_trust_report = last;
    for (const auto& m : h.missions) {
      if (m.position == pr.mission) {
        out.preference = by_objective(m.preference_weights);
        out.preference_health = first_of_two(m.preference_weights);
      }
    }
  }
  out.participant = p.id, out.study = study().name, out.step = pr.step;
  out.mission = pr.mission, out.site = pr.site, out.pilot = p.pilot;
  out.questionnaires = shown_questionnaires(study(), p.id, pr.mission);
  return out;
}

// ---- the steps before the missions ------------------------------------------------------------------------

// The answer-once steps (consent, the pre-experiment questionnaires, the post-mission ones, the completion), by
// the protocol's table: stored once under the step's answer kind with the items of the step's placement; a
// repeat changes nothing and returns what was stored.
Participants::Once Participants::answer_once(const std::string& token, Answer answer, int mission, const Json& payload,
                                             const Json& answers, const Json& event_detail, const Tab& tab) {
  Held h = hold(token, tab);
  const auto& p = h.p;
  const StepInfo& step = answered(answer);
  const std::string kind = answer_kind(answer, mission);
  if (auto stored = store_.answer(p.id, kind)) return {h.at.step, true, std::move(*stored)};
  std::vector<store::QuestionnaireItem> items;
  if (!step.placement.empty())
    items = check_placement(study(), *study::placement_from_string(step.placement), p.id, mission, answers);
  const Position next = next_of(h, answer, mission);
  bool written = false;
  if (step.kind == AnswerKind::questionnaire) {
    // The mission's measures as stored with its last trust report; the questionnaire scores are the exports'
    // (computed from the stored items, questionnaires.hpp).
    const std::string& measures = h.missions[static_cast<std::size_t>(mission - 1)].measures;
    written = store_.put_questionnaire(p.id, kind, mission, items, measures, progress_of(next));
    h.slot->live.reset();
  } else {
    written = store_.put_answer(p.id, kind, payload.dump(), items, progress_of(next));
  }
  if (written) log_.answer(p.id, std::string(step.event), mission, event_detail);
  publish(as_stored(p, next, written));
  return {next.step, false, std::nullopt};
}

// The completion URL and code of an end the participant reached (done: completion_code; declined:
// screened_out_code); none for a study without them. Only a participant at that end is given them.
// A declined participant is sent to completion_url only with their own code in it (a URL without
// {completion_code} would complete their submission).
std::pair<std::optional<std::string>, std::optional<std::string>> Participants::end_of(Step end) const {
  const auto& tb = study().testbed;
  const bool done = end == Step::done;
  const std::string& code = done ? tb.completion_code : tb.screened_out_code;
  const bool redirect = !tb.completion_url.empty() &&
                        (done || (!code.empty() && tb.completion_url.find("{completion_code}") != std::string::npos));
  return {redirect ? std::optional(tb.completion_link(code)) : std::nullopt,
          code.empty() ? std::nullopt : std::optional(code)};
}

ConsentResult Participants::consent(const std::string& token, bool accept, const Tab& tab) {
  const Answer answer = accept ? Answer::accept_consent : Answer::decline_consent;
  const Json given{{"accept", accept}};
  const Once once = answer_once(token, answer, 0, given, Json::object(), given, tab);
  const bool accepted = once.repeated ? Json::parse(*once.stored).at("accept").get<bool>() : accept;
  ConsentResult out{
      accepted, once.repeated ? transition(accepted ? Answer::accept_consent : Answer::decline_consent).to : once.step,
      once.repeated};
  if (!accepted) std::tie(out.redirect_url, out.completion_code) = end_of(Step::declined);
  return out;
}

StepResult Participants::answer(const std::string& token, Answer answer, int mission, const Json& answers,
                                const Tab& tab) {
  const Once once = answer_once(token, answer, mission, answers, answers, Json::object(), tab);
  return {once.step, once.repeated};
}

InstructionsResult Participants::instructions(const std::string& token,
                                              const std::map<std::string, std::string>& answers, const Tab& tab) {
  Held h = hold(token, tab);
  const auto& p = h.p;
  const std::string kind = answer_kind(Answer::instructions);
  if (const auto stored = store_.answer(p.id, kind)) {
    if (!Json::parse(*stored).value("screened_out", false)) return {true, {}, h.at.step, std::nullopt, true};
    InstructionsResult out{false, {}, h.at.step, std::nullopt, true};
    std::tie(out.redirect_url, out.completion_code) = end_of(Step::declined);
    return out;
  }
  const Position next = next_of(h, Answer::instructions);
  for (const auto& [id, answer] : answers) {
    const auto& qs = study().testbed.comprehension;
    if (std::none_of(qs.begin(), qs.end(), [&, &key = id](const auto& q) { return q.id == key; })) {
      throw InvalidInput("comprehension." + id + ": not a question of this study");
    }
  }
  check_comprehension_options(study(), answers);
  std::vector<std::string> wrong;
  for (const auto& q : study().testbed.comprehension) {
    const auto it = answers.find(q.id);
    if (it == answers.end() || it->second != q.answer) wrong.push_back(q.id);
  }
  const int attempt = log_.comprehension_attempts(p.id) + 1;
  const Json order = comprehension_orders(study(), p.id);
  const int limit = study().testbed.comprehension_attempts;
  if (!wrong.empty() && limit > 0 && attempt >= limit) {
    // The last attempt wrong: screened out, stored as the step's answer (declined: final, the place freed).
    const Position out_of_study = next_of(h, Answer::screen_out);
    const bool written = store_.put_answer(
        p.id, kind,
        Json{{"comprehension", answers}, {"attempts", attempt}, {"order", order}, {"screened_out", true}}.dump(), {},
        progress_of(out_of_study));
    if (written) {
      log_.answer(p.id, std::string(info(Step::instructions).event), 0,
                  {{"attempt", attempt},
                   {"correct", false},
                   {"wrong", wrong},
                   {"answers", answers},
                   {"order", order},
                   {"screened_out", true}});
    }
    publish(as_stored(p, out_of_study, written));
    InstructionsResult out{false, wrong, out_of_study.step, std::nullopt};
    std::tie(out.redirect_url, out.completion_code) = end_of(Step::declined);
    return out;
  }
  if (!wrong.empty()) {
    if (attempt > kMaxStoredAttempts) return {false, wrong, h.at.step, std::nullopt};
    log_.attempt(p.id, std::string(info(Step::instructions).event),
                 {{"attempt", attempt}, {"correct", false}, {"wrong", wrong}, {"answers", answers}, {"order", order}});
    return {false, wrong, h.at.step, std::nullopt};
  }
  const bool written =
      store_.put_answer(p.id, kind, Json{{"comprehension", answers}, {"attempts", attempt}, {"order", order}}.dump(),
                        {}, progress_of(next));
  if (written) {
    log_.answer(p.id, std::string(info(Step::instructions).event), 0,
                {{"attempt", attempt}, {"correct", true}, {"wrong", wrong}, {"answers", answers}, {"order", order}});
  }
  publish(as_stored(p, next, written));
  return {true, wrong, next.step, next.mission};
}

// ---- missions ---------------------------------------------------------------------------------------------

MissionStartResult Participants::start_mission(const std::string& token, int mission, const MissionStartInput& in,
                                               const Tab& tab) {
  Held h = hold(token, tab);
  const auto& p = h.p;
  if (mission < 1 || mission > study().missions()) {
    throw ServiceError(ErrorCode::not_found, "mission " + std::to_string(mission) + ": outside [1, " +
                                                 std::to_string(study().missions()) + "]");
  }
  for (const auto& m : h.missions) {
    if (m.position == mission) {
      return {mission,      study().sites, first_of_two(m.preference_weights), m.initial_trust, h.at.step,
              std::nullopt, true,          by_objective(m.preference_weights)};
    }
  }
  auto items = check_placement(study(), study::Placement::pre_mission, p.id, mission, in.questionnaires);
  const Position next = next_of(h, Answer::start_mission, mission);
  const Strategy strategy = experiment_.strategy(p.latin_row, mission);
  const Weights& w = in.preference;
  auto live = new_live(p, mission, w, in.initial_trust);  // first: it validates the values
  store::MissionRecord record{
      p.id, mission, std::string(to_string(strategy)), study().layout_seeds[mission - 1], w.at(0), in.initial_trust,
      "",   w};
  // questionnaires.csv's "preference" answers: the first objective's weight for 2 objectives (the paper's item
  // "health"), else one item per objective.
  const int m = task_.num_objectives();
  for (int k = m == 2 ? 0 : m - 1; k >= 0; --k) {
    items.insert(items.begin(), {p.id, mission, "preference", task_.objectives[static_cast<std::size_t>(k)].id,
                                 number_text(w[static_cast<std::size_t>(k)])});
  }
  const bool written = store_.start_mission(record, items, progress_of(next));
  h.slot->live = std::move(live);
  if (written) {
    Json detail = {{"initial_trust", in.initial_trust}};
    if (m == 2)
      detail["preference_health"] = w[0];
    else
      detail["preference"] = w;
    log_.answer(p.id, std::string(info(Step::mission_start).event), mission, detail);
  }
  publish(as_stored(p, next, written));
  return {mission, study().sites, first_of_two(w), in.initial_trust, next.step, next.site, false, by_objective(w)};
}

// What the world's objectives have spent in `mission` after its sites 1..`last` (model.md §7: health floored).
std::vector<double> Participants::world_spent(int mission, int last,
                                              const std::vector<store::TrialRecord>& trials) const {
  const Scenario& scenario = *experiment_.scenario();
  std::vector<double> spent(scenario.num_objectives(), 0.0);
  std::vector<const store::TrialRecord*> sites;
  for (const auto& tr : trials) {
    if (tr.mission == mission && tr.site <= last) sites.push_back(&tr);
  }
  std::sort(sites.begin(), sites.end(), [](const auto* a, const auto* b) { return a->site < b->site; });
  for (const auto* tr : sites) scenario.spend(spent, tr->threat, tr->action);
  return spent;
}

SitePrompt Participants::prompt_of(int mission, int site, const Prompt& prompt,
                                   const std::vector<store::TrialRecord>& trials) const {
  const Scenario& scenario = *experiment_.scenario();
  const int h = scenario.objective_index("health"), t = scenario.objective_index("time");
  const std::vector<double> spent = world_spent(mission, site - 1, trials);
  SitePrompt out{mission,
                 site,
                 study().sites,
                 prompt.after_scan,
                 prompt.recommendation,
                 search_times(study().costs),
                 std::nullopt,
                 std::nullopt,
                 experiment_.route(mission),
                 site,
                 world_of(spent)};
  if (h >= 0) out.health = scenario.objectives()[h].budget - spent[h];
  if (t >= 0) out.time_s = spent[t];
  return out;
}

SiteOutcome Participants::outcome_of(const store::TrialRecord& trial,
                                     const std::vector<store::TrialRecord>& trials) const {
  const Scenario& scenario = *experiment_.scenario();
  const int h = scenario.objective_index("health"), t = scenario.objective_index("time");
  const std::vector<double> before = world_spent(trial.mission, trial.site - 1, trials);
  std::vector<double> after = before;
  scenario.spend(after, trial.threat, trial.action);
  SiteOutcome out;
  out.threat = trial.threat;
  if (h >= 0) out.health = scenario.objectives()[h].budget - after[h], out.health_lost = after[h] - before[h];
  if (t >= 0) out.time_s = after[t], out.time_taken_s = after[t] - before[t];
  out.world = world_of(after);
  for (std::size_t k = 0; k < after.size(); ++k) out.cost.emplace_back(task_.objectives[k].id, after[k] - before[k]);
  return out;
}

SitePrompt Participants::site(const std::string& token, int mission, int site) {
  Held h = hold(token);
  const auto& p = h.p;
  const Position& pr = h.at;
  if (!((pr.step == Step::site || pr.step == Step::trust) && pr.mission == mission && pr.site == site)) {
    out_of_order(p, "site " + std::to_string(site) + " of mission " + std::to_string(mission));
  }
  Live& live = live_mission(h, mission);
  const double scan = experiment_.layout(mission).after_scan[site - 1];
  const Prompt& prompt = live.session->prompt(scan);
  if (pr.step == Step::site) {
    log_.shown(p.id, mission, site, {{"after_scan", prompt.after_scan}, {"recommendation", prompt.recommendation}});
  }
  return prompt_of(mission, site, prompt, h.trials);
}

ChoiceResult Participants::choice(const std::string& token, int mission, int site, const ChoiceInput& in,
                                  const Tab& tab) {
  Held h = hold(token, tab);
  const auto& p = h.p;
  const auto wait_of = [&](int action) {
    return std::lround(1000.0 * task_.actions.at(static_cast<std::size_t>(action)).wait_s);
  };
  for (const auto& t : h.trials) {
    if (t.mission == mission && t.site == site)
      return {outcome_of(t, h.trials), t.action, std::nullopt, true, wait_of(t.action), wait_left(t)};
  }
  const Position next = next_of(h, Answer::choice, mission, site);
  Live& live = live_mission(h, mission);
  const MissionLayout& layout = experiment_.layout(mission);
  const Prompt& prompt = live.session->prompt(layout.after_scan[site - 1]);
  store::TrialRecord trial{
      p.id,           mission,      site, prompt.after_scan, prompt.recommendation, in.action, layout.threat[site - 1],
      in.decision_ms, std::nullopt, ""};
  const long wait = wait_of(in.action);
  if (wait > 0) trial.wait_ends_ms = options_.now_ms() + wait;
  const bool written = store_.put_choice(trial, progress_of(next));
  h.trials.push_back(trial);
  if (written) {
    log_.choice(p.id, mission, site,
                {{"action", in.action}, {"decision_ms", in.decision_ms ? Json(*in.decision_ms) : Json(nullptr)}});
  }
  publish(as_stored(p, next, written));
  if (!written) {  // another server process stored this site's choice first: its wait, read back
    for (const auto& t : store_.trials(p.id)) {
      if (t.mission == mission && t.site == site) trial.wait_ends_ms = t.wait_ends_ms;
    }
  }
  return {outcome_of(trial, h.trials), in.action, next.step, false, wait, wait_left(trial)};
}

TrustResult Participants::trust(const std::string& token, int mission, int site, double trust_report, const Tab& tab) {
  Held h = hold(token, tab);
  const auto& p = h.p;
  const auto& trials = h.trials;
  const auto it =
      std::find_if(trials.begin(), trials.end(), [&](const auto& t) { return t.mission == mission && t.site == site; });
  const bool last = site == study().sites;
  const Answer answer = last ? Answer::last_trust_report : Answer::trust_report;
  const Step after = transition(answer).to;
  if (it != trials.end() && it->trust_report) return {after, *it->trust_report, h.at.step, true};
  if (it == trials.end()) out_of_order(p, answer_text(answer, mission, site));
  const Position next = next_of(h, answer, mission, site);
  if (const long left = wait_left(*it); left > 0) {
    throw ServiceError(ErrorCode::too_early,
                       answer_text(answer, mission, site) + ": the chosen action's wait has " + std::to_string(left) +
                           " ms left (server clock); nothing was stored",
                       0, left);
  }
  Live& live = live_mission(h, mission);
  live.session->prompt(it->after_scan);
  const SiteRecord record = live.session->submit({it->action, it->threat, trust_report});
  std::optional<std::string> measures;
  if (last) {
    auto records = live.records;
    records.push_back(record);
    study::MissionRow row;
    row.preference = h.missions[static_cast<std::size_t>(mission - 1)].preference_weights;
    study::fill_measures(row, *experiment_.scenario(), records);
    measures = study::to_json(row, study::Fields::record, study::Schema(*experiment_.scenario())).dump();
  }
  const Json rec = site_record_json(*experiment_.scenario(), record);
  bool written = false;
  try {
    written = store_.put_trust_report(p.id, mission, site, trust_report, rec.dump(), measures, progress_of(next));
  } catch (...) {
    h.slot->live.reset();  // the agent moved on but the store did not: rebuild from the store next time
    throw;
  }
  live.records.push_back(record);
  if (written) log_.trust(p.id, mission, site, {{"trust_report", trust_report}});
  publish(as_stored(p, next, written),
          TrialEvent{mission, site, std::string(to_string(experiment_.strategy(p.latin_row, mission))), trust_report,
                     record.trust_estimate});
  return {after, trust_report, next.step};
}

QuestionnaireResult Participants::questionnaire(const std::string& token, int mission, const Json& answers,
                                                const Tab& tab) {
  const Answer answer = mission == study().missions() ? Answer::last_questionnaire : Answer::questionnaire;
  const Once once = answer_once(token, answer, mission, Json::object(), answers, Json::object(), tab);
  return {once.repeated ? transition(answer).to : once.step, once.step, once.repeated};
}

CompleteResult Participants::complete(const std::string& token, const Json& answers, const Tab& tab) {
  const Once once = answer_once(token, Answer::complete, 0, answers, answers, Json::object(), tab);
  const auto [redirect, code] = end_of(Step::done);
  return {redirect, once.repeated ? transition(Answer::complete).to : once.step, once.repeated, code};
}

EventsResult Participants::events(const std::string& token, const std::vector<ClientEvent>& events) {
  Held h = hold(token);
  return log_.client(h.p.id, events);
}

}  // namespace tava::server

// The participant flow of the experiment server: enrolment (rate limit, pilot links, resumption, the
// server-side Latin square), the steps of protocol.hpp, and each mission's agent (a core Session of the
// study's Experiment, rebuilt after a restart by replaying the stored inputs).
//
// Every answer is written to the store (one durable transaction) before the call returns; a repeated answer
// is answered with what was stored and changes nothing. Thread-safe: the calls of one participant run one at a
// time (their lock; one store snapshot read under it, then at most one write), different participants in
// parallel.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tava/core/session.hpp"
#include "tava/protocol/protocol.hpp"
#include "tava/server/credentials.hpp"
#include "tava/server/event_hub.hpp"
#include "tava/server/events_log.hpp"
#include "tava/server/messages.hpp"
#include "tava/server/protect.hpp"
#include "tava/server/results.hpp"
#include "tava/server/slots.hpp"
#include "tava/server/token_index.hpp"
#include "tava/store/trial_store.hpp"
#include "tava/study/experiment.hpp"

namespace tava::server {

// The typed position of a stored participant (a step name this build does not know is a damaged database).
Position position_of(const store::ParticipantRecord& p);
// A stored JSON text as an object ({} when empty).
Json parse_or_empty(const std::string& text);
// The recruitment ids a participant enrolled with (as stored).
std::map<std::string, std::string> recruitment_of(const store::ParticipantRecord& p);
// A participant as the admin page lists them (and the admin events carry them).
ParticipantSummary participant_summary(const study::Experiment& experiment, const store::ParticipantRecord& p);
// The time-out rule of the study at `now_ms` (docs/api.md, "Time-outs"): the steps that wait for the
// participant's answer, silent since [testbed] timeout_min.
store::TimeOutRule time_out_rule(const study::Study& study, std::int64_t now_ms);
// The participant's status (the admin list, participants.csv): timed_out, declined, completed or active.
std::string participant_status(const store::ParticipantRecord& p);
// The participant's summary as an admin event ("participant"), with the trial when given.
void publish_participant(EventHub& events, const study::Experiment& experiment, const store::ParticipantRecord& p,
                         const std::optional<TrialEvent>& trial = std::nullopt);

class Participants {
 public:
  // The options are validated (ServiceOptions::validate). New participants record `study_version`.
  Participants(const study::Experiment& experiment, store::TrialStore& store, const ServiceOptions& options,
               EventHub& events, Credentials& credentials, int study_version = 1);
  ~Participants();

  // Whether `token` is a participant's of this study: indexed already (`refresh` false: no store read), or
  // after indexing the participants enrolled since the last look.
  bool holds(const std::string& token, bool refresh = true);
  // token = the participant's bearer token
  EnrollResult enroll(const std::string& study, const EnrollInput& input);
  // resumed: the page's first state call after a load that did not enrol the participant: a new tab id, the
  // newest (a tab_opened event); with take_over, an older tab taking the participant back (tab_taken_over).
  StateResult state(const std::string& token, bool resumed = false, bool take_over = false);
  // Every answer below carries the page load it comes from (`tab`, the Tava-Tab header): one other than the
  // participant's newest is refused (ServiceError other_tab, nothing stored); none given: not checked (API
  // clients without pages).
  ConsentResult consent(const std::string& token, bool accept, const Tab& tab = {});
  // The answers of the questionnaires of a placement ({questionnaire id: answers}, docs/questionnaires.md) are
  // checked against the study's definitions: a bad one is InvalidInput (400) and nothing is stored.
  // An answer-once step whose answer is its placement's questionnaires (protocol.hpp: demographics, and any
  // such step added to the table): stored once under the step's answer kind, then the step's transition.
  StepResult answer(const std::string& token, Answer answer, int mission, const Json& answers, const Tab& tab = {});
  InstructionsResult instructions(const std::string& token, const std::map<std::string, std::string>& answers,
                                  const Tab& tab = {});
  MissionStartResult start_mission(const std::string& token, int mission, const MissionStartInput& input,
                                   const Tab& tab = {});
  SitePrompt site(const std::string& token, int mission, int site);
  // The choice starts the chosen action's real wait (its wait_s, server clock): the trust report is refused
  // until it has elapsed (ServiceError too_early with the ms left, nothing stored).
  ChoiceResult choice(const std::string& token, int mission, int site, const ChoiceInput& input, const Tab& tab = {});
  TrustResult trust(const std::string& token, int mission, int site, double trust_report, const Tab& tab = {});
  QuestionnaireResult questionnaire(const std::string& token, int mission, const Json& answers,
                                    const Tab& tab = {});                                       // post-mission
  CompleteResult complete(const std::string& token, const Json& answers, const Tab& tab = {});  // the end ones
  // The page's events (POST /api/events), stored for the token's participant.
  EventsResult events(const std::string& token, const std::vector<ClientEvent>& events);

 private:
  struct Live;   // the current mission of a participant: Session + records
  struct Slot {  // one participant's lock and live mission
    std::mutex mutex;
    std::unique_ptr<Live> live;
  };
  struct Held {  // a participant's slot, locked, and their record, missions and trials read under the lock
    std::shared_ptr<Slot> slot;
    std::unique_lock<std::mutex> lock;
    store::ParticipantRecord p;
    Position at;  // p.progress, typed
    std::vector<store::MissionRecord> missions;
    std::vector<store::TrialRecord> trials;
  };

  [[nodiscard]] const study::Study& study() const { return experiment_.study(); }
  Held hold(const std::string& token);
  // hold() for an answer: refused (other_tab, one more tab conflict stored) when `tab` is not the newest.
  Held hold(const std::string& token, const Tab& tab);
  // A new newest tab for the held participant, stored, with its event when `resumed` (tab_opened or
  // tab_taken_over; detail: the step, and the ms left of a real wait the load came during); a new
  // participant's first page load stores none.
  std::string open_tab(Held& h, const std::string& event, bool resumed);
  // The ms left of the real wait of a chosen site (0: none or over), by the server's clock.
  [[nodiscard]] long wait_left(const store::TrialRecord& trial) const;
  // The completion URL and code of the end `end` (done or declined); none without them.
  [[nodiscard]] std::pair<std::optional<std::string>, std::optional<std::string>> end_of(Step end) const;
  Live& live_mission(Held& h, int mission);
  // An answer-once step's answer (the step's kind, placement and event in protocol.hpp): `payload` is stored,
  // `answers` are the placement's questionnaire answers, `event_detail` the detail of its answer event.
  struct Once {
    Step step;                          // where the participant is now
    bool repeated;                      // the answer was stored before: nothing changed
    std::optional<std::string> stored;  // then: the stored payload
  };
  Once answer_once(const std::string& token, Answer answer, int mission, const Json& payload, const Json& answers,
                   const Json& event_detail, const Tab& tab);
  std::unique_ptr<Live> new_live(const store::ParticipantRecord& p, int mission, const Weights& preference,
                                 double initial_trust) const;
  // The weights by objective id; the first weight when the task has 2 objectives (preference_health).
  [[nodiscard]] Amounts by_objective(const Weights& weights) const;
  [[nodiscard]] std::optional<double> first_of_two(const Weights& weights) const;
  // The world's amounts as the page shows them after `spent`: left of the budget ("bar"), used ("clock").
  [[nodiscard]] Amounts world_of(const std::vector<double>& spent) const;
  std::vector<double> world_spent(int mission, int last, const std::vector<store::TrialRecord>& trials) const;
  SitePrompt prompt_of(int mission, int site, const Prompt& prompt,
                       const std::vector<store::TrialRecord>& trials) const;
  SiteOutcome outcome_of(const store::TrialRecord& trial, const std::vector<store::TrialRecord>& trials) const;
  void publish(const store::ParticipantRecord& p, const std::optional<TrialEvent>& trial = std::nullopt);
  // `p` as the store holds them after a write that moves them to `next`: built here (updated now) when the
  // write was applied, read from the store when it was not.
  store::ParticipantRecord as_stored(const store::ParticipantRecord& p, const Position& next, bool written);
  // Where `answer` (for the mission and site its call names) moves the held participant, from the transition
  // table; out_of_order when it is not the answer of their current step, mission and site.
  Position next_of(const Held& h, Answer answer, int mission = 0, int site = 0) const;
  [[noreturn]] void out_of_order(const store::ParticipantRecord& p, const std::string& wanted) const;

  const study::Experiment& experiment_;
  store::TrialStore& store_;
  const ServiceOptions& options_;
  EventHub& events_;
  Credentials& credentials_;
  const study::Task task_;  // the study's, once
  const int study_version_;
  TokenIndex tokens_;
  std::unique_ptr<RateLimiter> enroll_limiter_;
  Slots<Slot> slots_;  // by participant id
  EventsLog log_;
};

}  // namespace tava::server

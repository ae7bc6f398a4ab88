// The participants' events stream (events.csv of data.md; docs/data.md): the server's own events, stored with
// the server clock when it serves a site or stores an answer, and the page's events of POST /api/events; their
// summary per participant (device, viewport, hidden time, reloads: participants.csv, the admin list); and the
// comprehension check's option order per participant.
//
// The server's events are written after the answer they follow (a second transaction): an answer whose event
// could not be stored stays stored (the call fails with store_unavailable; a repeat is answered as repeated).
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tava/server/results.hpp"
#include "tava/store/trial_store.hpp"
#include "tava/study/study.hpp"

namespace tava::server {

using Json = nlohmann::json;

// Limits of POST /api/events (docs/api.md).
inline constexpr std::size_t kMaxEventsPerRequest = 50;
inline constexpr std::size_t kMaxEventDetailBytes = 1024;       // the detail object as JSON text
inline constexpr std::int64_t kMaxEventsPerParticipant = 5000;  // stored events of all sources; beyond: 413
// The details of a participant's stored events, in bytes: the page's events, reloads and comprehension attempts
// are not stored beyond (the page's: 413).
inline constexpr std::int64_t kMaxEventBytesPerParticipant = 256 * 1024;

// One event of the page, decoded and validated (decode_client_events).
struct ClientEvent {
  std::string event;
  double client_ms = 0.0;  // ms since the page loaded (performance.now())
  int mission = 0, site = 0;
  Json detail = Json::object();
};

// The body of POST /api/events: {"events": [{"event", "client_ms", "mission"?, "site"?, "detail"?}, …]} with
// 1 to kMaxEventsPerRequest events; event names and each name's detail keys are a fixed list (unknown keys are
// errors). Throws InvalidInput naming the field.
std::vector<ClientEvent> decode_client_events(const Json& body);

// A participant's events, summarised.
struct EventSummary {
  std::string device;  // of the first load event; empty: none
  std::optional<int> viewport_width, viewport_height;
  double hidden_s = 0.0;  // the hidden_ms of the visible events, in s
  int reloads = 0;        // page loads that resumed the participant (tab_opened, or a reload stored before 007)
};
// What the events say about one site of a participant (trials.csv: reloads, wait_interrupted, hidden_ms).
struct SiteEvents {
  int reloads = 0;                // page loads during the site
  bool wait_interrupted = false;  // a page load or take-over during the chosen action's real wait
  double hidden_ms = 0.0;         // the page hidden during the site
};
// By (mission, site), for the events of one participant.
std::map<std::pair<int, int>, SiteEvents> site_events(const std::vector<store::EventRecord>& events);
// By participant id (participants with events only).
std::map<std::string, EventSummary> summarise_events(const std::vector<store::EventRecord>& events);
// Whether `hidden_s` is above the study's [testbed] flag_hidden_s (never when it is 0).
bool flag_hidden(const study::Testbed& testbed, double hidden_s);

// The options of the study's comprehension question `index` in the order participant `participant_id` sees
// them: shuffled by a stream seeded from the study's name and the participant's id (the same after a restart).
std::vector<std::string> comprehension_options(const study::Study& study, const std::string& participant_id,
                                               std::size_t index);
// Every question's order for the participant: {question id: [options]}.
Json comprehension_orders(const study::Study& study, const std::string& participant_id);

class EventsLog {
 public:
  explicit EventsLog(store::TrialStore& store) : store_(store) {}

  // The server's events (no client_ms). shown: once per site (the first time its prompt is served).
  void shown(const std::string& participant, int mission, int site, Json detail);
  void choice(const std::string& participant, int mission, int site, Json detail);
  void trust(const std::string& participant, int mission, int site, Json detail);
  // Any other answer stored (consent, demographics, a comprehension attempt, a mission's start, a
  // questionnaire, the completion); detail.answer names it.
  void answer(const std::string& participant, const std::string& answer, int mission, Json detail);
  // What a participant may repeat at will, stored only while they hold fewer than kMaxEventsPerParticipant
  // events: a wrong comprehension attempt (an answer event that stores no answer), and a new tab: tab_opened
  // (a page load that resumed the participant: a returning recruitment id's enrolment, or GET
  // /api/state?resume=1) or tab_taken_over (?resume=1&take_over=1).
  void attempt(const std::string& participant, const std::string& answer, Json detail);
  void tab(const std::string& participant, const std::string& event, int mission, int site, Json detail);
  // The page's events: all stored, or none (ServiceError too_large beyond kMaxEventsPerParticipant).
  EventsResult client(const std::string& participant, const std::vector<ClientEvent>& events);

  // The participant's comprehension attempts stored so far (their answer events).
  int comprehension_attempts(const std::string& participant);

 private:
  void append(const std::string& participant, const std::string& event, int mission, int site, const Json& detail);
  store::TrialStore& store_;
};

}  // namespace tava::server

// The experiment server's service layer, one unit per job: the study compiled once (study::Experiment), the
// participant flow (participants.hpp, with the token index of token_index.hpp), the researcher's side
// (admin.hpp: lists, exports, report, credentials), the agent API (agents.hpp), agent keys and pilot links
// (credentials.hpp) and the admin events (event_hub.hpp); the studies a server serves (Studies) with its admin
// accounts and sessions (accounts.hpp). No HTTP here:
// inputs are decoded values (ranges checked by the api layer), problems are thrown as ServiceError / InvalidInput and
// mapped to HTTP status in one place (api.cpp).
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>
#include <string>
#include <vector>

#include "tava/server/accounts.hpp"
#include "tava/server/admin.hpp"
#include "tava/server/agents.hpp"
#include "tava/server/credentials.hpp"
#include "tava/server/event_hub.hpp"
#include "tava/server/messages.hpp"
#include "tava/server/participants.hpp"
#include "tava/server/token_index.hpp"
#include "tava/store/trial_store.hpp"
#include "tava/study/experiment.hpp"
#include "tava/study/study.hpp"

namespace tava::server {

// A study's lifecycle (docs/api.md, "Studies"): draft (nobody enrols) → pilot (pilot links enrol) → live (everyone
// enrols; pilot links too) → paused (new arrivals are refused with study_paused, running participants continue) →
// closed (read-only: every participant write is refused with study_closed). Any state may follow any other.
enum class Lifecycle { draft, pilot, live, paused, closed };
inline constexpr std::string_view kLifecycleNames[] = {"draft", "pilot", "live", "paused", "closed"};
std::string_view to_string(Lifecycle state);
// InvalidInput naming `field`, the value and the accepted names.
Lifecycle lifecycle_from_string(const std::string& field, const std::string& name);

// Where a served study came from: the command line (served when given there; live the first time) or the admin
// page (POST /api/admin/studies; a draft the first time, served again at every start).
enum class Origin { command_line, admin };

class Service {
 public:
  // Compiles and registers the study in the store: the first time as version 1 (live from the command line, a
  // draft from the admin page); a definition whose participant-facing texts differ from the stored newest one
  // (study::study_differences) as the next version; InvalidInput naming the keys when its design differs, or
  // for options out of range.
  Service(study::Study study, store::TrialStore& store, ServiceOptions options = {},
          Origin origin = Origin::command_line);
  ~Service();  // closes the event hub
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  [[nodiscard]] const std::string& study_id() const { return experiment_.study().name; }
  [[nodiscard]] study::Devices devices() const { return experiment_.study().testbed.devices; }  // [testbed] devices
  [[nodiscard]] const std::string& admin_token() const { return admin_.admin_token(); }
  [[nodiscard]] const study::Experiment& experiment() const { return experiment_; }
  EventHub& events() { return events_; }
  Participants& participants() { return participants_; }
  Admin& admin() { return admin_; }
  Agents& agents() { return agents_; }
  Credentials& credentials() { return credentials_; }

  // The version of the texts served (1, 2, …: store::StoredStudy::version), recorded with every participant.
  [[nodiscard]] int version() const { return stored_.version; }
  // The state, as stored (read again at most once a second, so a change by another server process on the same
  // database applies here within a second).
  Lifecycle state();
  void set_state(Lifecycle state);
  // POST /api/studies/<study>/enroll under the lifecycle: draft refuses (study_not_open), pilot takes pilot
  // links only (study_not_open), paused takes only a running participant's page enrolling again with their
  // token and recruitment id (study_paused), closed refuses (study_closed).
  EnrollResult enroll(const std::string& study, const EnrollInput& input);
  // Every other participant write: refused (study_closed) when the study is closed.
  void require_writable();

 private:
  // Members in construction order: each unit refers to the ones above it.
  ServiceOptions options_;
  study::Experiment experiment_;
  store::TrialStore& store_;
  store::StoredStudy stored_;  // as registered: the version served
  EventHub events_;
  Credentials credentials_;
  Participants participants_;
  Admin admin_;
  Agents agents_;
  std::mutex state_mutex_;
  Lifecycle state_ = Lifecycle::live;
  std::chrono::steady_clock::time_point state_read_{};
};

// The studies one server serves (docs/api.md, "Studies"): each its own Service (its Experiment, Latin square,
// caps, pilot links, agent keys, events, exports and report), all on one store, with one admin token. A request
// finds its study by the study in its path (/api/studies/<study>/enroll), the participant's token, the agent's
// id or the key's study, or ?study=<name> (admin routes). Thread-safe; a Service lives as long as the registry
// (one replaced by a newer version of its texts stays, unserved, until then).
class Studies {
 public:
  // The options' admin token is made once here when empty (every study's admin token is this one).
  Studies(store::TrialStore& store, ServiceOptions options = {});
  ~Studies();
  Studies(const Studies&) = delete;
  Studies& operator=(const Studies&) = delete;

  // Serves the study (Service's registration). A study of the same name already served: replaced by this
  // definition when its texts changed (the next version), kept when nothing changed; InvalidInput when its
  // design changed. `added` (when given) says whether the study was not served before.
  Service& add(study::Study study, Origin origin = Origin::command_line, bool* added = nullptr);
  // Every study the store holds from the admin page that is not served yet, from its newest stored definition
  // (at start: what was added at run time is served again). Returns their names.
  std::vector<std::string> add_stored();

  [[nodiscard]] std::vector<Service*> all() const;  // in the order they were first served
  [[nodiscard]] Service* find(const std::string& name) const;
  [[nodiscard]] Service& first() const;  // the first served (InvalidInput when none)
  // `name` when given (not_found naming the choices when not served); else the only study (invalid_input naming
  // the choices when several are served).
  [[nodiscard]] Service& choose(const std::optional<std::string>& name) const;
  // The study of a participant's token (the first study when no study knows it: its answer is 401).
  [[nodiscard]] Service& by_participant_token(const std::string& token) const;
  // The study of an agent of the agent API (the first study when the id is unknown: its answer is 404).
  [[nodiscard]] Service& by_agent(const std::string& agent) const;
  [[nodiscard]] const std::string& admin_token() const { return options_.admin_token; }
  [[nodiscard]] store::TrialStore& store() const { return store_; }
  // The admin accounts and sessions of the server (one set for all its studies).
  Accounts& accounts() { return accounts_; }

 private:
  store::TrialStore& store_;
  ServiceOptions options_;
  Accounts accounts_;
  mutable std::shared_mutex mutex_;
  std::vector<std::string> order_;
  std::map<std::string, Service*> served_;
  std::vector<std::unique_ptr<Service>> owned_;  // every Service made, the replaced ones too
};

}  // namespace tava::server

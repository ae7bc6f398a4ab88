// The experiment server's service layer, one unit per job: the study compiled once (study::Experiment), the
// participant flow (participants.hpp, with the token index of token_index.hpp), the researcher's side
// (admin.hpp: lists, exports, report, credentials), the agent API (agents.hpp), agent keys and pilot links
// (credentials.hpp), the admin events (event_hub.hpp) and the admin accounts and sessions (accounts.hpp). No HTTP here:
// inputs are decoded values (ranges checked by the api layer), problems are thrown as ServiceError / InvalidInput and
// mapped to HTTP status in one place (api.cpp).
#pragma once

#include <string>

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

class Service {
 public:
  // Compiles and registers the study in the store (InvalidInput if the store holds another definition under
  // its name, or for options out of range).
  Service(study::Study study, store::TrialStore& store, ServiceOptions options = {});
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
  Accounts& accounts() { return accounts_; }

 private:
  // Members in construction order: each unit refers to the ones above it.
  ServiceOptions options_;
  study::Experiment experiment_;
  store::TrialStore& store_;
  EventHub events_;
  Credentials credentials_;
  Participants participants_;
  Admin admin_;
  Agents agents_;
  Accounts accounts_;
};

}  // namespace tava::server

#include "tava/server/service.hpp"

#include <algorithm>
#include <chrono>

namespace tava::server {

int least_filled_row(const std::vector<int>& counts) {
  return static_cast<int>(std::min_element(counts.begin(), counts.end()) - counts.begin());
}

std::int64_t ServiceOptions::now_ms() const {
  if (clock_ms) return clock_ms();
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void ServiceOptions::validate() const {
  // At least 128 bits when it is random hex (openssl rand -hex 16): 32 characters.
  if (!admin_token.empty() && (admin_token.size() < 32 || admin_token.size() > 200)) {
    throw InvalidInput("--admin-token: has " + std::to_string(admin_token.size()) +
                       " characters, needs 32 to 200 (at least 128 bits, e.g. openssl rand -hex 16)");
  }
  for (unsigned char c : admin_token) {
    if (c <= 0x20 || c >= 0x7f) throw InvalidInput("--admin-token: must be printable ASCII without spaces");
  }
  if (enroll_per_minute < 0 || enroll_per_minute > 1e6) {
    throw InvalidInput("enrolment rate: " + format_value(enroll_per_minute) +
                       " per minute is outside [0, 1000000] (0: no limit)");
  }
  if (enroll_burst < 1 || enroll_burst > 1000000) {
    throw InvalidInput("enrolment burst: " + std::to_string(enroll_burst) + " is outside [1, 1000000]");
  }
  if (agent_max_agents < 1 || agent_max_agents > 1000000) {
    throw InvalidInput("agent key cap: " + std::to_string(agent_max_agents) + " agents is outside [1, 1000000]");
  }
  if (agent_max_sites && (*agent_max_sites < 1 || *agent_max_sites > 10000)) {
    throw InvalidInput("agent key cap: " + std::to_string(*agent_max_sites) + " sites per agent is outside [1, 10000]");
  }
  for (std::size_t i = 0; i < agent_keys.size(); ++i) {
    const std::string& key = agent_keys[i];
    if (key.size() < 16 || key.size() > 200) {
      throw InvalidInput("agent key " + std::to_string(i + 1) + ": has " + std::to_string(key.size()) +
                         " characters, needs 16 to 200 (e.g. 32 random hex digits: openssl rand -hex 16)");
    }
    for (unsigned char c : key) {
      if (c <= 0x20 || c >= 0x7f)
        throw InvalidInput("agent key " + std::to_string(i + 1) + ": must be printable ASCII without spaces");
    }
  }
}

namespace {

ServiceOptions validated(ServiceOptions options) {
  options.validate();
  return options;
}

// The store, with the study registered in it. The stored definition leaves out the operational keys
// (max_participants, fast_answer_ms): they change no participant's agent, so a running study may change them,
// and databases made before they existed match.
store::TrialStore& registered(store::TrialStore& store, const study::Study& study) {
  store.register_study(study.name, study::to_toml(study, false));
  return store;
}

}  // namespace

Service::Service(study::Study study, store::TrialStore& store, ServiceOptions options)
    : options_(validated(std::move(options))),
      experiment_(std::move(study)),
      store_(registered(store, experiment_.study())),
      credentials_(store_, experiment_.study().name, experiment_.study().sites, options_),
      participants_(experiment_, store_, options_, events_, credentials_),
      admin_(experiment_, store_, options_, events_, credentials_,
             options_.admin_token.empty() ? random_token() : options_.admin_token),
      agents_(experiment_, store_) {}

Service::~Service() {
  events_.close();
}

}  // namespace tava::server

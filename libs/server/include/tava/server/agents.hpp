// The agent API: a program creates an agent (with an agent key of Credentials) and drives it site by site —
// recommend for a site's scan, then the outcome — the same core Session as the participants' missions, built
// from the study's Experiment, stored after every call and rebuilt by replay after a restart. Thread-safe:
// the calls of one agent run one at a time.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "tava/core/session.hpp"
#include "tava/server/credentials.hpp"
#include "tava/server/messages.hpp"
#include "tava/server/results.hpp"
#include "tava/server/slots.hpp"
#include "tava/store/trial_store.hpp"
#include "tava/study/experiment.hpp"

namespace tava::server {

class Agents {
 public:
  Agents(const study::Experiment& experiment, store::TrialStore& store);
  ~Agents();

  AgentCreated create(const AgentKey& key, const AgentCreateInput& input);
  // agent = the agent's id, token = its bearer token
  AgentPrompt recommend(const std::string& agent, const std::string& token, const RecommendInput& input);
  AgentOutcome outcome(const std::string& agent, const std::string& token, const OutcomeInput& input);
  AgentState state(const std::string& agent, const std::string& token);

 private:
  struct Live;  // an agent's Session and records
  struct Slot {
    std::mutex mutex;
    std::unique_ptr<Live> live;
  };
  struct Held {  // an agent's slot, locked, and its record and sites read under the lock
    std::shared_ptr<Slot> slot;
    std::unique_lock<std::mutex> lock;
    store::AgentRecord a;
    std::vector<store::AgentSiteRecord> sites;
  };
  Held hold(const std::string& agent, const std::string& token);
  Live& live(Held& h);
  [[nodiscard]] AgentPrompt agent_prompt(const Session& s, const Prompt& p) const;
  [[nodiscard]] const std::string& action_id(int action) const;
  // A site as stored (encode(AgentSite)), with the action ids filled in.
  [[nodiscard]] AgentSite stored_site(const std::string& record) const;

  const study::Experiment& experiment_;
  store::TrialStore& store_;
  Slots<Slot> slots_;  // by agent id
};

}  // namespace tava::server

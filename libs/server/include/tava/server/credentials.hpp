// The study's agent keys and pilot links: stored as SHA-256 only (protect.hpp), looked up by comparing every
// credential of the kind in constant time (no query takes a secret or its hash), listed, made and revoked
// for the admin page; the agent keys given to `tava serve --agent-key` registered at start.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tava/server/messages.hpp"
#include "tava/server/results.hpp"
#include "tava/store/trial_store.hpp"

namespace tava::server {

using Json = nlohmann::json;

// An agent key, checked: its credential and caps.
struct AgentKey {
  std::string id, label;
  int max_agents = 0, max_sites = 0;
};

class Credentials {
 public:
  // Stores the agent keys of `options.agent_keys` (the options are validated: ServiceOptions::validate).
  Credentials(store::TrialStore& store, std::string study, int study_sites, const ServiceOptions& options);

  // The agent key of "Authorization: Bearer <key>": unauthorized when missing, unknown or revoked, or given
  // to another start of tava serve.
  AgentKey authorize_agent_key(const std::string& key);
  // The credential id of a pilot link's code: forbidden when unknown or revoked.
  std::string pilot_link_of(const std::string& code);

  // For the admin page (the caller checks the admin token); kind: "agent_key" or "pilot_link". The secret
  // (key, or code and link) is in the reply of `create` only.
  std::vector<CredentialView> list(const std::string& kind);
  CredentialView create(const std::string& kind, const CredentialInput& input);
  // Revokes the credential `id` of `kind` (not_found when there is none); the credential as stored afterwards.
  CredentialView revoke(const std::string& kind, const std::string& id);

 private:
  [[nodiscard]] CredentialView view(const store::CredentialRecord& c) const;
  [[nodiscard]] bool active(const store::CredentialRecord& c) const;  // agent keys: not revoked, given to this start
  std::optional<store::CredentialRecord> find(const std::string& kind, const std::string& secret);

  store::TrialStore& store_;
  std::string study_;
  int study_sites_;
  int agent_max_agents_;
  std::vector<std::string> command_line_key_hashes_;
};

}  // namespace tava::server

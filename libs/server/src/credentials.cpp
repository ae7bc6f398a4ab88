#include "tava/server/credentials.hpp"

#include <algorithm>

#include "tava/server/protect.hpp"
#include "tava/server/token_index.hpp"

namespace tava::server {

namespace {
const char* what(const std::string& kind) {
  return kind == "agent_key" ? "agent key" : "pilot link";
}
}  // namespace

Credentials::Credentials(store::TrialStore& store, std::string study, int study_sites, const ServiceOptions& options)
    : store_(store), study_(std::move(study)), study_sites_(study_sites), agent_max_agents_(options.agent_max_agents) {
  for (std::size_t i = 0; i < options.agent_keys.size(); ++i) {
    store::CredentialRecord c;
    c.id = "k-" + random_token().substr(0, 12);
    c.kind = "agent_key", c.study = study_, c.hash = sha256_hex(options.agent_keys[i]), c.origin = "command_line";
    c.label = "tava serve --agent-key #" + std::to_string(i + 1);
    c.max_agents = options.agent_max_agents, c.max_sites = options.agent_max_sites;
    store_.put_credential(c);
    command_line_key_hashes_.push_back(c.hash);
  }
}

bool Credentials::active(const store::CredentialRecord& c) const {
  if (c.origin == "command_line" && std::find(command_line_key_hashes_.begin(), command_line_key_hashes_.end(),
                                              c.hash) == command_line_key_hashes_.end()) {
    return false;  // given to another start of tava serve, not to this one
  }
  return !c.revoked_at;
}

CredentialView Credentials::view(const store::CredentialRecord& c) const {
  CredentialView v;
  v.id = c.id, v.label = c.label, v.origin = c.origin, v.created = c.created_at, v.revoked = c.revoked_at;
  v.agent_key = c.kind == "agent_key", v.uses = c.uses;
  if (v.agent_key) {
    v.max_agents = c.max_agents.value_or(agent_max_agents_);
    v.max_sites = c.max_sites.value_or(study_sites_);
  }
  return v;
}

std::optional<store::CredentialRecord> Credentials::find(const std::string& kind, const std::string& secret) {
  const std::string hash = sha256_hex(secret);
  std::optional<store::CredentialRecord> found;
  for (auto& c : store_.credentials(study_, kind)) {
    if (tokens_equal(c.hash, hash)) found = std::move(c);
  }
  return found;
}

std::vector<CredentialView> Credentials::list(const std::string& kind) {
  std::vector<CredentialView> out;
  for (const auto& c : store_.credentials(study_, kind)) {
    CredentialView v = view(c);
    if (kind == "agent_key") v.active = active(c);
    out.push_back(std::move(v));
  }
  return out;
}

CredentialView Credentials::create(const std::string& kind, const CredentialInput& in) {
  store::CredentialRecord c;
  const bool agent = kind == "agent_key";
  const std::string secret = agent ? "ak_" + random_token() : random_token();
  c.id = (agent ? "k-" : "l-") + random_token().substr(0, 12);
  c.kind = kind, c.study = study_, c.hash = sha256_hex(secret), c.origin = "admin", c.label = in.label;
  if (agent) {
    c.max_agents = in.max_agents.value_or(agent_max_agents_);
    c.max_sites = in.max_sites;
  }
  CredentialView v = view(store_.put_credential(c));
  if (agent) {
    v.key = secret;
    v.active = true;
  } else {
    v.code = secret;
    v.link = "/s/" + study_ + "?pilot=" + secret;
  }
  return v;
}

CredentialView Credentials::revoke(const std::string& kind, const std::string& id) {
  const auto by_id = [&]() -> std::optional<store::CredentialRecord> {
    for (auto& c : store_.credentials(study_, kind)) {
      if (c.id == id) return std::move(c);
    }
    return std::nullopt;
  };
  if (!by_id() || !store_.revoke_credential(study_, id)) {
    throw ServiceError(ErrorCode::not_found, std::string(what(kind)) + " '" + id + "': unknown");
  }
  CredentialView v = view(*by_id());
  if (kind == "agent_key") v.active = false;
  return v;
}

std::string Credentials::pilot_link_of(const std::string& code) {
  const auto c = find("pilot_link", code);
  if (!c) {
    throw ServiceError(ErrorCode::forbidden,
                       "pilot: not a pilot link of this study; ask the researcher for the link the admin page made");
  }
  if (c->revoked_at)
    throw ServiceError(ErrorCode::forbidden, "pilot: this pilot link was revoked; ask the researcher for a new one");
  return c->id;
}

AgentKey Credentials::authorize_agent_key(const std::string& key) {
  if (key.empty()) {
    throw ServiceError(ErrorCode::unauthorized,
                       "Authorization: an agent key (Bearer) is required to create agents; the researcher makes one "
                       "on the admin page or with tava serve --agent-key");
  }
  const auto c = find("agent_key", key);
  const bool configured =
      c && (c->origin != "command_line" || std::find(command_line_key_hashes_.begin(), command_line_key_hashes_.end(),
                                                     c->hash) != command_line_key_hashes_.end());
  if (!configured) throw ServiceError(ErrorCode::unauthorized, "Authorization: not an agent key of this study");
  if (c->revoked_at)
    throw ServiceError(ErrorCode::unauthorized, "Authorization: this agent key was revoked (" + *c->revoked_at + ")");
  return {c->id, c->label, c->max_agents.value_or(agent_max_agents_), c->max_sites.value_or(study_sites_)};
}

}  // namespace tava::server

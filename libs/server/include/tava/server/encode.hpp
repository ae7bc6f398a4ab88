// The JSON of the service's results (results.hpp): the replies of docs/api.md (api.cpp encodes with these),
// the admin events, and the stored JSON of a site (participants' trials, agents' sites), which reads back with
// decode_agent_site. Keys as docs/api.md names them; numbers keep their C++ type (an int is written as one).
#pragma once

#include <nlohmann/json.hpp>

#include "tava/core/session.hpp"
#include "tava/server/accounts.hpp"
#include "tava/server/results.hpp"

namespace tava::protocol {
// A step as the replies and events name it (its kSteps name).
inline void to_json(nlohmann::json& j, Step step) {
  j = std::string(to_string(step));
}
}  // namespace tava::protocol

namespace tava::server {

using Json = nlohmann::json;

// The protocol's steps for the pages (GET /api/state, the admin list), in protocol order.
Json steps_json();
// The rest of the protocol for the pages (GET /api/state): `placements` {step: questionnaire placement},
// `endpoints` {name: {method, path, answers?: step}}, `recruitment_keys` [{key, platform, role}],
// `error_codes` {code: HTTP status}.
void put_protocol(Json& out);

Json encode(const EnrollResult& r);
Json encode(const SitePrompt& r);
Json encode(const StateResult& r);
Json encode(const ConsentResult& r);
Json encode(const StepResult& r);
Json encode(const InstructionsResult& r);
Json encode(const MissionStartResult& r);
Json encode(const ChoiceResult& r);
Json encode(const TrustResult& r);
Json encode(const QuestionnaireResult& r);
Json encode(const CompleteResult& r);
Json encode(const EventsResult& r);

Json encode(const ParticipantSummary& r);
Json encode(const ParticipantEvent& r);
Json encode(const ParticipantList& r);
Json encode(const TrustHistory& r);
Json encode(const CredentialView& r);
Json encode(const CredentialList& r);

// Admin accounts (docs/api.md, "Admin accounts"): who is signed in, a new session (its csrf; the cookie goes
// into Set-Cookie only), the accounts without their hashes, the audit log.
Json encode(const Principal& r);
Json encode(const NewSession& r);
Json encode(const std::vector<store::AccountRecord>& r);
Json encode(const std::vector<store::AuditRecord>& r);

Json encode(const AgentCreated& r);
Json encode(const AgentPrompt& r);
Json encode(const AgentOutcome& r);
Json encode(const AgentSite& r);  // as stored: the outcome with its "prompt"
Json encode(const AgentState& r);

// The stored JSON of a site's record: the `record` columns of its trials.csv row (study/dataset.hpp) and
// belief_updated. Participants' trials and the agent API's outcomes keep it.
Json site_record_json(const Scenario& scenario, const SiteRecord& record);
// An agent's site as encode(AgentSite) stored it (nlohmann::json exceptions when it is not).
AgentSite decode_agent_site(const Json& stored, const study::Schema& schema = {});

}  // namespace tava::server

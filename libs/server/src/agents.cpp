#include "tava/server/agents.hpp"

#include <algorithm>

#include "tava/server/encode.hpp"
#include "tava/server/participants.hpp"
#include "tava/server/token_index.hpp"
#include "tava/study/agent.hpp"
#include "tava/study/dataset.hpp"

namespace tava::server {

struct Agents::Live {
  std::unique_ptr<Session> session;
  std::vector<SiteRecord> records;
};

Agents::Agents(const study::Experiment& experiment, store::TrialStore& store)
    : experiment_(experiment), store_(store) {}

Agents::~Agents() = default;

AgentCreated Agents::create(const AgentKey& key, const AgentCreateInput& in) {
  const study::Study& study = experiment_.study();
  if (in.study != study.name)
    throw ServiceError(ErrorCode::not_found,
                       "study '" + in.study + "': not served here (this server runs '" + study.name + "')");
  const auto strategy = strategy_from_string(in.strategy);
  if (!strategy)
    throw InvalidInput("strategy: '" + in.strategy +
                       "' is not one of non-learner, non-adaptive-learner, adaptive-learner, aligned");
  const int sites = in.prior_threats ? static_cast<int>(in.prior_threats->size()) : study::agent_sites(study, in.sites);
  if (in.sites && in.prior_threats && *in.sites != sites) {
    throw InvalidInput("sites: " + std::to_string(*in.sites) + " differs from the " + std::to_string(sites) +
                       " prior_threats");
  }
  if (sites > key.max_sites) {
    throw InvalidInput((in.prior_threats ? "prior_threats: " + std::to_string(sites) + " sites are"
                                         : "sites: " + std::to_string(sites) + " is") +
                       " above the cap of agent key '" + key.label + "' (" + key.id + "): 1 to " +
                       std::to_string(key.max_sites) + " sites per agent");
  }
  Json config = {{"sites", sites},
                 {"prior_threats", in.prior_threats.value_or(study::agent_prior_threats(study, sites))}};
  if (in.robot_health_weight) config["robot_health_weight"] = *in.robot_health_weight;
  if (in.robot_weights) config["robot_weights"] = *in.robot_weights;
  study::agent_robot_weights(experiment_.scenario()->num_objectives(), *strategy, in.robot_health_weight,
                             in.robot_weights);  // InvalidInput naming the key (aligned without one)
  store::AgentRecord record{"a-" + random_token().substr(0, 16), random_token(),   study.name,    in.participant,
                            std::string(to_string(*strategy)),   in.initial_trust, config.dump(), key.id};
  auto live = std::make_unique<Live>();
  // Validates everything (and fits θ) before anything is stored.
  live->session = std::make_unique<Session>(
      study::agent_session_config(experiment_, *strategy, in.robot_health_weight,
                                  config["prior_threats"].get<std::vector<double>>(), in.robot_weights),
      in.initial_trust);
  switch (store_.create_agent(record, key.max_agents)) {
    case store::AgentCreation::created:
      break;
    case store::AgentCreation::revoked:
      throw ServiceError(ErrorCode::unauthorized, "Authorization: this agent key was revoked");
    case store::AgentCreation::at_cap:
      throw ServiceError(ErrorCode::limit_reached, "agent key '" + key.label + "' (" + key.id + "): has made its " +
                                                       std::to_string(key.max_agents) +
                                                       " agents (its max_agents); ask the researcher for another key");
  }
  {
    const auto held = slots_.get(record.id);
    std::lock_guard lock(held->mutex);
    held->live = std::move(live);
  }
  return {record.id, record.token, sites, record.strategy, study.name};
}

// As hold() for participants: the agent's calls run one at a time, its sites read after the lock is taken.
Agents::Held Agents::hold(const std::string& agent, const std::string& token) {
  if (token.empty())
    throw ServiceError(ErrorCode::unauthorized, "Authorization: the agent's token (Bearer) is required");
  auto a = store_.agent(agent);
  if (!a) throw ServiceError(ErrorCode::not_found, "agent '" + agent + "': unknown");
  if (!tokens_equal(a->token, token))
    throw ServiceError(ErrorCode::forbidden, "Authorization: the token is not this agent's");
  Held h;
  h.slot = slots_.get(a->id);
  h.lock = std::unique_lock(h.slot->mutex);
  h.a = std::move(*a);
  h.sites = store_.agent_sites(h.a.id);
  return h;
}

Agents::Live& Agents::live(Held& h) {
  auto& slot = h.slot->live;
  const auto& a = h.a;
  const auto& sites = h.sites;  // as above: another process may have stored outcomes since
  const auto outcomes = static_cast<std::size_t>(
      std::count_if(sites.begin(), sites.end(), [](const auto& site) { return !site.record.empty(); }));
  if (slot && slot->records.size() == outcomes) return *slot;
  const Json config = Json::parse(a.config);
  const Strategy strategy = *strategy_from_string(a.strategy);
  std::optional<double> weight;
  if (config.contains("robot_health_weight")) weight = config["robot_health_weight"].get<double>();
  std::optional<Weights> weights;
  if (config.contains("robot_weights")) weights = config["robot_weights"].get<Weights>();
  auto live = std::make_unique<Live>();
  live->session = std::make_unique<Session>(
      study::agent_session_config(experiment_, strategy, weight, config["prior_threats"].get<std::vector<double>>(),
                                  weights),
      a.initial_trust);
  for (const auto& site : sites) {
    live->session->prompt(site.after_scan);
    if (!site.record.empty())
      live->records.push_back(live->session->submit({*site.action, *site.threat, *site.trust_report}));
  }
  slot = std::move(live);
  return *slot;
}

AgentPrompt Agents::agent_prompt(const Session& s, const Prompt& p) const {
  return {p.site + 1,
          s.sites(),
          p.after_scan,
          p.recommendation,
          p.q,
          p.trust_estimate,
          false,
          action_id(p.recommendation),
          s.belief().mean()};
}

const std::string& Agents::action_id(int action) const {
  return experiment_.scenario()->actions().at(static_cast<std::size_t>(action));
}

AgentSite Agents::stored_site(const std::string& record) const {
  AgentSite site = decode_agent_site(Json::parse(record), study::Schema(*experiment_.scenario()));
  site.prompt.recommendation_id = action_id(site.prompt.recommendation);
  site.outcome.recommendation_id = action_id(site.outcome.recommendation);
  return site;
}

AgentPrompt Agents::recommend(const std::string& agent, const std::string& token, const RecommendInput& in) {
  Held h = hold(agent, token);
  const auto& a = h.a;
  Live& live = this->live(h);
  Session& s = *live.session;
  const int current = s.site() + 1;
  if (in.site < current) {
    for (const auto& stored : h.sites) {
      if (stored.site != in.site) continue;
      if (stored.after_scan != in.after_scan) {
        throw ServiceError(ErrorCode::out_of_order, "site " + std::to_string(in.site) +
                                                        ": already recommended for after_scan " +
                                                        format_value(stored.after_scan) + "; the site is complete");
      }
      AgentPrompt out = stored_site(stored.record).prompt;
      out.repeated = true;
      return out;
    }
  }
  if (s.finished() || in.site != current) {
    throw ServiceError(ErrorCode::out_of_order,
                       "site " + std::to_string(in.site) + ": the agent's current site is " +
                           (s.finished() ? std::string("none (all ") + std::to_string(s.sites()) + " done)"
                                         : std::to_string(current)));
  }
  if (s.phase() == Session::Phase::awaiting_response) {
    for (const auto& stored : h.sites) {
      if (stored.site == in.site && stored.after_scan != in.after_scan) {
        throw ServiceError(ErrorCode::out_of_order, "site " + std::to_string(in.site) +
                                                        ": already recommended for after_scan " +
                                                        format_value(stored.after_scan) + "; report its outcome first");
      }
    }
  }
  const Prompt& p = s.prompt(in.after_scan);
  store_.put_agent_scan(a.id, in.site, in.after_scan);
  return agent_prompt(s, p);
}

AgentOutcome Agents::outcome(const std::string& agent, const std::string& token, const OutcomeInput& in) {
  Held h = hold(agent, token);
  const auto& a = h.a;
  Live& live = this->live(h);
  Session& s = *live.session;
  for (const auto& stored : h.sites) {
    if (stored.site == in.site && !stored.record.empty()) {
      AgentOutcome out = stored_site(stored.record).outcome;
      out.repeated = true;
      return out;
    }
  }
  if (s.finished() || in.site != s.site() + 1 || s.phase() != Session::Phase::awaiting_response) {
    throw ServiceError(ErrorCode::out_of_order, "outcome of site " + std::to_string(in.site) +
                                                    ": call recommend for site " + std::to_string(s.site() + 1) +
                                                    " first");
  }
  double scan = 0.0;
  for (const auto& stored : h.sites) {
    if (stored.site == in.site) scan = stored.after_scan;
  }
  const AgentPrompt prompt = agent_prompt(s, s.prompt(scan));
  const SiteRecord record = s.submit({in.action, in.threat, in.trust_report});
  const Scenario& scenario = *live.session->config().scenario;
  const AgentOutcome out{study::trial_row(study::MissionRow{}, scenario, record),
                         record.belief_updated,
                         in.site,
                         record.after_scan,
                         record.recommendation,
                         record.action,
                         record.threat,
                         record.trust_report,
                         s.finished(),
                         false,
                         action_id(record.recommendation),
                         record.weight_estimate,
                         study::Schema(scenario)};
  try {
    store_.put_agent_outcome(a.id, in.site, in.action, in.threat, in.trust_report,
                             encode(AgentSite{out, prompt}).dump());
  } catch (...) {
    h.slot->live.reset();  // rebuild from the store next time
    throw;
  }
  live.records.push_back(record);
  return out;
}

AgentState Agents::state(const std::string& agent, const std::string& token) {
  Held h = hold(agent, token);
  const auto& a = h.a;
  Live& live = this->live(h);
  AgentState out{a.id,
                 a.study,
                 a.participant,
                 a.strategy,
                 a.initial_trust,
                 live.session->sites(),
                 live.session->finished() ? std::nullopt : std::optional(live.session->site() + 1),
                 live.session->finished(),
                 {}};
  for (const auto& stored : h.sites) {
    if (!stored.record.empty()) out.records.push_back(stored_site(stored.record));
  }
  return out;
}

}  // namespace tava::server

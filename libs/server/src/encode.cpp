#include "tava/server/encode.hpp"

#include <array>
#include <cmath>

#include "tava/protocol/protocol.hpp"

namespace tava::server {

namespace {

Json search_times(const SearchTimes& t) {
  return {{"alone", t.alone}, {"armored", t.armored}};
}

Json optional_text(const std::optional<std::string>& text) {
  return text ? Json(*text) : Json(nullptr);
}

// Sets out[key] when the value is there.
void put(Json& out, const char* key, const std::optional<double>& v) {
  if (v) out[key] = *v;
}

// {objective id: amount}; left out when there are none.
void put(Json& out, const char* key, const Amounts& amounts) {
  if (amounts.empty()) return;
  Json o = Json::object();
  for (const auto& [id, v] : amounts) o[id] = v;
  out[key] = o;
}

Json outcome_json(const SiteOutcome& o) {
  Json out = {{"threat", o.threat}};
  put(out, "health", o.health);
  put(out, "time_s", o.time_s);
  put(out, "health_lost", o.health_lost);
  put(out, "time_taken_s", o.time_taken_s);
  put(out, "world", o.world);
  put(out, "cost", o.cost);
  return out;
}

Json record_json(const study::TrialRow& row, bool belief_updated, const study::Schema& schema = {}) {
  Json out = study::to_json(row, study::Fields::record, schema);
  out["belief_updated"] = belief_updated;
  return out;
}

// The task as the page shows it (docs/api.md, GET /api/state): wait_ms = round(1000 · wait_s).
Json task_json(const study::Task& task) {
  Json objectives = Json::array(), actions = Json::array();
  for (const auto& o : task.objectives) {
    objectives.push_back({{"id", o.id},
                          {"label", o.label},
                          {"unit", o.unit},
                          {"budget", o.budget},
                          {"floored", o.floored},
                          {"display", o.display}});
  }
  for (const auto& a : task.actions) {
    actions.push_back({{"id", a.id},
                       {"label", a.label},
                       {"description", a.description},
                       {"wait_ms", std::lround(1000.0 * a.wait_s)}});
  }
  return {{"objectives", objectives}, {"actions", actions}};
}

void mark_repeated(Json& out, bool repeated) {
  if (repeated) out["repeated"] = true;
}

}  // namespace

// The pages take the step names from here.
Json steps_json() {
  Json out = Json::array();
  for (const auto& s : kSteps) {
    out.push_back({{"step", std::string(s.name)}, {"phase", std::string(to_string(s.phase))}, {"final", s.final}});
  }
  return out;
}

void put_protocol(Json& out) {
  Json placements = Json::object(), endpoints = Json::object(), keys = Json::array(), codes = Json::object();
  for (const auto& s : kSteps) {
    if (!s.placement.empty()) placements[std::string(s.name)] = std::string(s.placement);
  }
  for (const auto& e : kEndpoints) {
    Json j = {{"method", std::string(e.method)}, {"path", std::string(e.pattern)}};
    for (const auto& s : kSteps) {
      if (s.answered_by == e.endpoint) j["answers"] = s.step;
    }
    endpoints[std::string(e.name)] = j;
  }
  static constexpr std::array<std::string_view, 3> kRoles{"participant", "study", "session"};
  for (const auto& k : kRecruitmentKeys) {
    keys.push_back({{"key", std::string(k.name)},
                    {"platform", std::string(k.platform)},
                    {"role", std::string(kRoles[static_cast<std::size_t>(k.role)])}});
  }
  for (const auto& c : kErrorCodes) codes[std::string(c.name)] = c.status;
  out["placements"] = placements;
  out["endpoints"] = endpoints;
  out["recruitment_keys"] = keys;
  out["error_codes"] = codes;
}

// ---- participants -------------------------------------------------------------------------------------

Json encode(const EnrollResult& r) {
  return {
      {"token", r.token}, {"participant", r.participant}, {"state", r.state}, {"resumed", r.resumed}, {"tab", r.tab}};
}

Json encode(const SitePrompt& r) {
  Json route = Json::array();
  for (const auto& [x, y] : r.route) route.push_back({x, y});
  Json out = {{"mission", r.mission},
              {"site", r.site},
              {"sites", r.sites},
              {"after_scan", r.after_scan},
              {"recommendation", r.recommendation},
              {"search_time_s", search_times(r.search_time_s)},
              {"map", {{"route", route}, {"current", r.current}}}};
  put(out, "health", r.health);
  put(out, "time_s", r.time_s);
  put(out, "world", r.world);
  return out;
}

Json encode(const StateResult& r) {
  Json missions = Json::array();
  for (const auto& m : r.missions)
    missions.push_back({{"position", m.position}, {"sites", m.sites}, {"layout_seed", m.layout_seed}});
  const TestbedConfig& c = r.config;
  Json comprehension = Json::array();
  for (const auto& q : c.comprehension)
    comprehension.push_back({{"id", q.id}, {"question", q.question}, {"options", q.options}});
  Json config = {{"consent_text", c.consent_text},
                 {"instructions_text", c.instructions_text},
                 {"debrief_text", c.debrief_text},
                 {"comprehension", comprehension},
                 {"sites", c.sites},
                 {"missions", c.missions},
                 {"start_health", c.start_health},
                 {"health_loss", c.health_loss},
                 {"search_time_s", search_times(c.search_time_s)},
                 {"trust_slider_step", c.trust_slider_step},
                 {"timing", {{"robot_ms", c.robot_ms}, {"search_ms", c.search_ms}}},
                 {"has_completion_url", c.has_completion_url},
                 {"contact", c.contact},
                 {"institution", c.institution},
                 {"ethics_approval", c.ethics_approval}};
  if (!c.task.objectives.empty()) config["task"] = task_json(c.task);
  Json current = Json::object();
  if (r.prompt) {
    current = encode(*r.prompt);
  } else if (r.chosen) {
    current = outcome_json(r.chosen->outcome);
    current["site"] = r.chosen->site;
    current["after_scan"] = r.chosen->after_scan;
    current["recommendation"] = r.chosen->recommendation;
    current["action"] = r.chosen->action;
    current["wait_ms_left"] = r.chosen->wait_ms_left;
  } else if (r.done) {
    current = {{"redirect_url", optional_text(r.redirect_url)}, {"completion_code", optional_text(r.completion_code)}};
    if (r.screened_out) current["screened_out"] = true;
  } else if (r.mission_end) {
    Json end = {{"sites", r.mission_end->sites},
                {"threats", r.mission_end->threats},
                {"performance", r.mission_end->performance}};
    put(end, "end", r.mission_end->end);
    current["mission_end"] = end;
  }
  if (r.last_trust_report) current["last_trust_report"] = *r.last_trust_report;
  put(current, "preference", r.preference);
  put(current, "preference_health", r.preference_health);
  Json questionnaires = Json::array();
  for (const auto& q : r.questionnaires) questionnaires.push_back(study::to_json(*q.definition, q.order));
  Json out = {{"participant", r.participant},
              {"study", r.study},
              {"step", r.step},
              {"mission", r.mission},
              {"site", r.site},
              {"pilot", r.pilot},
              {"missions", missions},
              {"config", config},
              {"current", current},
              {"steps", steps_json()},
              {"questionnaires", questionnaires}};
  if (r.tab) out["tab"] = *r.tab;
  put_protocol(out);
  return out;
}

Json encode(const ConsentResult& r) {
  Json out = {{"accept", r.accept}, {"step", r.step}};
  if (!r.accept)
    out["redirect_url"] = optional_text(r.redirect_url), out["completion_code"] = optional_text(r.completion_code);
  mark_repeated(out, r.repeated);
  return out;
}

Json encode(const StepResult& r) {
  Json out = {{"step", r.step}};
  mark_repeated(out, r.repeated);
  return out;
}

Json encode(const InstructionsResult& r) {
  Json wrong = Json::array();
  for (const auto& id : r.wrong) wrong.push_back(id);
  Json out = {{"correct", r.correct}, {"wrong", wrong}, {"step", r.step}};
  if (r.mission) out["mission"] = *r.mission;
  if (r.step == Step::declined) {
    out["redirect_url"] = optional_text(r.redirect_url);
    out["completion_code"] = optional_text(r.completion_code);
  }
  mark_repeated(out, r.repeated);
  return out;
}

Json encode(const MissionStartResult& r) {
  Json out = {{"mission", r.mission}, {"sites", r.sites}, {"initial_trust", r.initial_trust}, {"step", r.step}};
  put(out, "preference_health", r.preference_health);
  put(out, "preference", r.preference);
  if (r.site) out["site"] = *r.site;
  mark_repeated(out, r.repeated);
  return out;
}

Json encode(const ChoiceResult& r) {
  Json out = outcome_json(r.outcome);
  out["action"] = r.action;
  out["wait_ms"] = r.wait_ms;
  out["wait_ms_left"] = r.wait_ms_left;
  if (r.step) out["step"] = *r.step;
  mark_repeated(out, r.repeated);
  return out;
}

Json encode(const TrustResult& r) {
  Json out = {{"next", r.next}, {"trust_report", r.trust_report}, {"step", r.step}};
  mark_repeated(out, r.repeated);
  return out;
}

Json encode(const QuestionnaireResult& r) {
  Json out = {{"next", r.next}, {"step", r.step}};
  mark_repeated(out, r.repeated);
  return out;
}

Json encode(const CompleteResult& r) {
  Json out = {{"redirect_url", optional_text(r.redirect_url)},
              {"step", r.step},
              {"completion_code", optional_text(r.completion_code)}};
  mark_repeated(out, r.repeated);
  return out;
}

// ---- admin --------------------------------------------------------------------------------------------

Json encode(const EventsResult& r) {
  return {{"stored", r.stored}};
}

Json encode(const ParticipantSummary& r) {
  Json recruitment = Json::object();
  for (const auto& [k, v] : r.recruitment) recruitment[k] = v;
  Json order = Json::array();
  for (const auto& s : r.condition_order) order.push_back(s);
  return {{"id", r.id},
          {"recruitment", recruitment},
          {"pilot", r.pilot},
          {"excluded", r.excluded},
          {"step", r.step},
          {"mission", r.mission},
          {"site", r.site},
          {"latin_row", r.latin_row},
          {"condition_order", order},
          {"started", r.started},
          {"updated", r.updated},
          {"status", r.status},
          {"source", r.source}};
}

Json encode(const ParticipantEvent& r) {
  Json doc = {{"participant", encode(r.participant)}};
  if (r.trial) {
    doc["trial"] = {{"mission", r.trial->mission},
                    {"site", r.trial->site},
                    {"strategy", r.trial->strategy},
                    {"trust_report", r.trial->trust_report},
                    {"trust_estimate", r.trial->trust_estimate}};
  }
  return doc;
}

Json encode(const ParticipantList& r) {
  Json list = Json::array();
  for (const auto& p : r.participants) {
    Json j = encode(p.summary);
    j["median_answer_gap_ms"] = p.median_answer_gap_ms ? Json(*p.median_answer_gap_ms) : Json(nullptr);
    j["median_decision_ms"] = p.median_decision_ms ? Json(*p.median_decision_ms) : Json(nullptr);
    j["flag_fast"] = p.flag_fast;
    j["tab_conflicts"] = p.tab_conflicts;
    j["device"] = p.device.empty() ? Json(nullptr) : Json(p.device);
    j["hidden_s"] = p.hidden_s;
    j["reloads"] = p.reloads;
    j["flag_hidden"] = p.flag_hidden;
    list.push_back(std::move(j));
  }
  return {{"study", r.study},
          {"sites", r.sites},
          {"fast_answer_ms", r.fast_answer_ms},
          {"flag_hidden_s", r.flag_hidden_s},
          {"participants", list},
          {"steps", steps_json()}};
}

Json encode(const TrustHistory& r) {
  Json missions = Json::array();
  for (const auto& m : r.missions) {
    Json sites = Json::array();
    for (const auto& s : m.sites) {
      Json site = {{"site", s.site}, {"trust_report", s.trust_report}, {"trust_estimate", s.trust_estimate}};
      put(site, "health_weight_estimate", s.health_weight_estimate);
      if (!s.weight_estimates.empty()) site["weight_estimates"] = s.weight_estimates;
      sites.push_back(std::move(site));
    }
    missions.push_back(
        {{"mission", m.mission}, {"strategy", m.strategy}, {"initial_trust", m.initial_trust}, {"sites", sites}});
  }
  return {{"participant", r.participant}, {"missions", missions}};
}

Json encode(const CredentialView& r) {
  Json j = {{"id", r.id},
            {"label", r.label},
            {"origin", r.origin},
            {"created", r.created},
            {"revoked", optional_text(r.revoked)}};
  if (r.agent_key) {
    j["agents"] = r.uses;
    j["max_agents"] = r.max_agents;
    j["max_sites"] = r.max_sites;
  } else {
    j["participants"] = r.uses;
  }
  if (r.active) j["active"] = *r.active;
  if (r.key) j["key"] = *r.key;
  if (r.code) j["code"] = *r.code;
  if (r.link) j["link"] = *r.link;
  return j;
}

Json encode(const CredentialList& r) {
  Json list = Json::array();
  for (const auto& c : r.credentials) list.push_back(encode(c));
  return {{"study", r.study}, {r.agent_keys ? "keys" : "links", list}};
}

// ---- agents -------------------------------------------------------------------------------------------

Json encode(const AgentCreated& r) {
  return {
      {"agent_id", r.agent_id}, {"token", r.token}, {"sites", r.sites}, {"strategy", r.strategy}, {"study", r.study}};
}

Json encode(const AgentPrompt& r) {
  Json out = {{"site", r.site},
              {"sites", r.sites},
              {"after_scan", r.after_scan},
              {"recommendation", r.recommendation},
              {"q", r.q},
              {"trust_estimate", r.trust_estimate}};
  if (!r.recommendation_id.empty()) out["recommendation_id"] = r.recommendation_id;
  if (!r.weight_estimates.empty()) out["weight_estimates"] = r.weight_estimates;
  mark_repeated(out, r.repeated);
  return out;
}

Json encode(const AgentOutcome& r) {
  Json out = record_json(r.record, r.belief_updated, r.schema);
  if (!r.recommendation_id.empty()) out["recommendation_id"] = r.recommendation_id;
  if (!r.weight_estimates.empty()) out["weight_estimates"] = r.weight_estimates;
  out["site"] = r.site;
  out["after_scan"] = r.after_scan;
  out["recommendation"] = r.recommendation;
  out["action"] = r.action;
  out["threat"] = r.threat;
  out["trust_report"] = r.trust_report;
  out["finished"] = r.finished;
  mark_repeated(out, r.repeated);
  return out;
}

Json encode(const AgentSite& r) {
  Json out = encode(r.outcome);
  out["prompt"] = encode(r.prompt);
  return out;
}

Json encode(const AgentState& r) {
  Json records = Json::array();
  for (const auto& s : r.records) records.push_back(encode(s));
  return {{"agent_id", r.agent_id},
          {"study", r.study},
          {"participant", r.participant},
          {"strategy", r.strategy},
          {"initial_trust", r.initial_trust},
          {"sites", r.sites},
          {"site", r.site ? Json(*r.site) : Json(nullptr)},
          {"finished", r.finished},
          {"records", records}};
}

Json site_record_json(const Scenario& scenario, const SiteRecord& record) {
  return record_json(study::trial_row(study::MissionRow{}, scenario, record), record.belief_updated,
                     study::Schema(scenario));
}

AgentSite decode_agent_site(const Json& stored, const study::Schema& schema) {
  AgentSite s;
  AgentOutcome& o = s.outcome;
  o.schema = schema;
  study::from_json(stored, o.record, study::Fields::record, schema);
  // Sites stored before these keys existed have neither (the agent fills the id in).
  o.recommendation_id = stored.value("recommendation_id", "");
  o.weight_estimates = stored.value("weight_estimates", std::vector<double>{});
  o.belief_updated = stored.at("belief_updated").get<bool>();
  o.site = stored.at("site").get<int>();
  o.after_scan = stored.at("after_scan").get<double>();
  o.recommendation = stored.at("recommendation").get<int>();
  o.action = stored.at("action").get<int>();
  o.threat = stored.at("threat").get<int>();
  o.trust_report = stored.at("trust_report").get<double>();
  o.finished = stored.at("finished").get<bool>();
  const Json& p = stored.at("prompt");
  s.prompt.site = p.at("site").get<int>();
  s.prompt.sites = p.at("sites").get<int>();
  s.prompt.after_scan = p.at("after_scan").get<double>();
  s.prompt.recommendation = p.at("recommendation").get<int>();
  s.prompt.q = p.at("q").get<std::vector<double>>();
  s.prompt.trust_estimate = p.at("trust_estimate").get<double>();
  s.prompt.recommendation_id = p.value("recommendation_id", "");
  s.prompt.weight_estimates = p.value("weight_estimates", std::vector<double>{});
  return s;
}

Json encode(const Principal& r) {
  Json out{{"name", r.actor},
           {"role", std::string(to_string(r.role))},
           {"account", r.account.has_value()},
           {"must_change_password", r.must_change}};
  if (!r.cookie.empty()) out["csrf"] = Accounts::csrf_of(r.cookie);
  return out;
}

Json encode(const NewSession& r) {
  Json out = encode(r.principal);
  out["expires_ms"] = r.expires_ms;
  return out;
}

Json encode(const std::vector<store::AccountRecord>& r) {
  Json list = Json::array();
  for (const auto& a : r) {
    list.push_back({{"name", a.name},
                    {"role", a.role},
                    {"must_change_password", a.must_change},
                    {"created_at", a.created_at},
                    {"password_set_at", a.password_set_at}});
  }
  return {{"accounts", list}};
}

Json encode(const std::vector<store::AuditRecord>& r) {
  Json list = Json::array();
  for (const auto& a : r) {
    list.push_back({{"seq", a.seq},
                    {"at", a.at},
                    {"actor", a.actor},
                    {"client", a.client},
                    {"action", a.action},
                    {"detail", a.detail},
                    {"status", a.status}});
  }
  return {{"entries", list}};
}

}  // namespace tava::server

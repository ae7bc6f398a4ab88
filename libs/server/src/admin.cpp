#include "tava/server/admin.hpp"

#include "tava/report/report.hpp"
#include "tava/server/participants.hpp"
#include "tava/server/protect.hpp"
#include "tava/server/token_index.hpp"
#include "tava/server/questionnaires.hpp"
#include "tava/study/dataset.hpp"

namespace tava::server {

Admin::Admin(const study::Experiment& experiment, store::TrialStore& store, const ServiceOptions& options,
             EventHub& events, Credentials& credentials, std::string admin_token)
    : experiment_(experiment),
      store_(store),
      options_(options),
      events_(events),
      credentials_(credentials),
      admin_token_(std::move(admin_token)) {}

void Admin::require_admin(const std::string& token) const {
  if (token.empty())
    throw ServiceError(Problem::unauthorized, "Authorization: the admin token (Bearer or ?token=) is required");
  if (!tokens_equal(token, admin_token_))
    throw ServiceError(Problem::unauthorized, "Authorization: not the admin token");
}

std::map<std::string, double> Admin::answer_gaps() {
  std::map<std::string, double> out;
  const auto times = store_.trial_times(experiment_.study().name);
  for (std::size_t i = 0; i < times.size();) {
    std::size_t j = i;
    while (j < times.size() && times[j].participant == times[i].participant) ++j;
    const std::vector<store::TrialTimes> one(times.begin() + static_cast<std::ptrdiff_t>(i),
                                             times.begin() + static_cast<std::ptrdiff_t>(j));
    if (const auto gap = median_answer_gap_ms(one)) out[times[i].participant] = *gap;
    i = j;
  }
  return out;
}

Json Admin::participants(const std::string& token) {
  require_admin(token);
  const auto gaps = answer_gaps();
  const int threshold = experiment_.study().testbed.fast_answer_ms;
  Json list = Json::array();
  for (const auto& p : store_.participants(experiment_.study().name)) {
    Json j = participant_summary(experiment_, p);
    const auto gap = gaps.find(p.id);
    j["median_answer_gap_ms"] = gap == gaps.end() ? Json(nullptr) : Json(gap->second);
    j["flag_fast"] = gap != gaps.end() && gap->second < threshold;
    list.push_back(std::move(j));
  }
  return {{"study", experiment_.study().name},
          {"sites", experiment_.study().sites},
          {"fast_answer_ms", threshold},
          {"participants", list},
          {"steps", steps_json()}};
}

Json Admin::trust(const std::string& token, const std::string& participant) {
  require_admin(token);
  const auto p = store_.participant(participant);
  if (!p || p->study != experiment_.study().name)
    throw ServiceError(Problem::not_found, "participant '" + participant + "': unknown");
  const auto trials = store_.trials(p->id);
  Json missions = Json::array();
  for (const auto& m : store_.missions(p->id)) {
    Json sites = Json::array();
    for (const auto& t : trials) {
      if (t.mission != m.position || !t.trust_report) continue;
      study::TrialRow row;
      study::from_json(Json::parse(t.record), row, study::Fields::record);
      sites.push_back({{"site", t.site},
                       {"trust_report", *t.trust_report},
                       {"trust_estimate", row.trust_estimate},
                       {"health_weight_estimate", row.health_weight_estimate}});
    }
    missions.push_back(
        {{"mission", m.position}, {"strategy", m.strategy}, {"initial_trust", m.initial_trust}, {"sites", sites}});
  }
  return {{"participant", p->id}, {"missions", missions}};
}

Json Admin::exclude(const std::string& token, const std::string& participant, bool excluded) {
  require_admin(token);
  const auto p = store_.participant(participant);
  if (!p || p->study != experiment_.study().name)
    throw ServiceError(Problem::not_found, "participant '" + participant + "': unknown");
  store_.set_excluded(p->id, excluded);
  const auto now = store_.participant(p->id);
  publish_participant(events_, experiment_, *now);
  return participant_summary(experiment_, *now);
}

// participants.csv of data.md ("files added by the study instrument"), with the columns the server measures
// so far; every participant of the group, excluded ones too (excluded = 1).
std::string Admin::participants_csv(bool pilot) {
  const auto columns = participant_columns(experiment_.study());
  std::string out = study::participants_header(columns);
  const auto gaps = answer_gaps();
  const auto completed = store_.answer_times(experiment_.study().name, answer_kind(Answer::complete));
  for (const auto& p : store_.participants(experiment_.study().name)) {
    if (p.pilot != pilot) continue;
    const auto recruitment = recruitment_of(p);
    const auto gap = gaps.find(p.id);
    const auto done = completed.find(p.id);
    const bool fast = gap != gaps.end() && gap->second < experiment_.study().testbed.fast_answer_ms;
    const auto answers = participant_cells(experiment_.study(), store_.questionnaire_items(p.id));
    std::vector<std::string> cells;
    for (const auto& c : columns) {
      const auto it = answers.find(c);
      cells.push_back(it == answers.end() ? "" : it->second);
    }
    study::append_csv(out,
                      study::ParticipantRow{experiment_.study().name, p.id, "human", recruitment_platform(recruitment),
                                            p.pilot ? 1 : 0, p.excluded ? 1 : 0, p.created_at,
                                            done != completed.end() ? done->second : "", fast ? 1 : 0},
                      cells);
  }
  return out;
}

std::string Admin::export_locked(const std::string& file, bool pilot) {
  if (file == "participants.csv") return participants_csv(pilot);
  std::string out;
  const auto score_columns = mission_score_columns(experiment_.study());
  if (file == "missions.csv")
    out = study::missions_header(score_columns);
  else if (file == "trials.csv")
    out = study::trials_header();
  else if (file == "questionnaires.csv")
    out = study::questionnaires_header();
  else
    throw ServiceError(
        Problem::not_found,
        "export '" + file + "': not one of missions.csv, trials.csv, questionnaires.csv, participants.csv");
  for (const auto& p : store_.participants(experiment_.study().name)) {
    if (p.excluded || p.pilot != pilot) continue;
    const auto missions = store_.missions(p.id);
    const auto strategy = [&](int mission) -> std::string {
      for (const auto& m : missions) {
        if (m.position == mission) return m.strategy;
      }
      return "";
    };
    if (file == "missions.csv") {
      const auto items = store_.questionnaire_items(p.id);
      for (const auto& m : missions) {
        if (m.measures.empty()) continue;  // the mission's last site is not reported yet
        study::MissionRow row;
        study::from_json(Json::parse(m.measures), row, study::Fields::record);
        row.study = experiment_.study().name, row.participant = p.id, row.source = "human", row.mission = m.position;
        row.strategy = m.strategy;
        row.prior = m.strategy == "aligned" ? "stated-preference" : experiment_.prior_name();
        row.layout_seed = m.layout_seed;
        row.preference_health = m.preference_health, row.initial_trust = m.initial_trust;
        // The questionnaire scores, from the stored answers (the definitions' scoring, questionnaires.hpp).
        auto scores = mission_scores(experiment_.study(), items, m.position);
        const auto take = [&](const char* column) -> std::optional<double> {
          const auto it = scores.find(column);
          return it == scores.end() ? std::nullopt : it->second;
        };
        row.muir_trust = take("muir_trust"), row.reliance_intentions = take("reliance_intentions");
        row.workload = take("workload");
        std::vector<std::string> cells;
        for (const auto& c : score_columns) {
          cells.emplace_back();
          if (const auto v = take(c.c_str())) study::append_number(cells.back(), *v);
        }
        study::append_csv(out, row, cells);
      }
    } else if (file == "trials.csv") {
      for (const auto& t : store_.trials(p.id)) {
        if (!t.trust_report) continue;
        study::TrialRow row;
        study::from_json(Json::parse(t.record), row, study::Fields::record);
        row.study = experiment_.study().name, row.participant = p.id, row.source = "human", row.mission = t.mission;
        row.strategy = strategy(t.mission), row.site = t.site;
        row.after_scan = t.after_scan, row.threat = t.threat;
        row.recommendation = t.recommendation, row.action = t.action, row.trust_report = *t.trust_report;
        row.decision_ms = t.decision_ms;
        study::append_csv(out, row);
      }
    } else {
      for (const auto& q : store_.questionnaire_items(p.id)) {
        const bool in_mission = q.mission > 0;
        study::append_csv(out, study::QuestionnaireRow{
                                   experiment_.study().name, p.id, in_mission ? std::optional(q.mission) : std::nullopt,
                                   in_mission ? strategy(q.mission) : "", q.instrument, q.item, q.response,
                                   q.position > 0 ? std::optional(q.position) : std::nullopt});
      }
    }
  }
  return out;
}

std::string Admin::export_csv(const std::string& token, const std::string& file, bool pilot) {
  require_admin(token);
  return export_locked(file, pilot);
}

std::string Admin::report(const std::string& token, bool pilot) {
  require_admin(token);
  if (!options_.report) throw ServiceError(Problem::unavailable, "report: not available in this server");
  const std::string missions = export_locked("missions.csv", pilot), trials = export_locked("trials.csv", pilot),
                    questionnaires = export_locked("questionnaires.csv", pilot);
  try {
    report::Tables tables = report::tables_from_csv(missions, trials, questionnaires);
    tables.source =
        "study " + experiment_.study().name + (pilot ? ", pilot participants" : "") + ", exported by tava serve";
    return options_.report(tables);
  } catch (const InvalidInput& e) {
    throw ServiceError(Problem::unavailable,
                       std::string("report: the data collected so far do not allow it (") + e.what() + ")");
  }
}

Json Admin::credentials(const std::string& token, const std::string& kind) {
  require_admin(token);
  return {{"study", experiment_.study().name}, {kind == "agent_key" ? "keys" : "links", credentials_.list(kind)}};
}

Json Admin::create_credential(const std::string& token, const std::string& kind, const CredentialInput& input) {
  require_admin(token);
  return credentials_.create(kind, input);
}

Json Admin::revoke_credential(const std::string& token, const std::string& kind, const std::string& id) {
  require_admin(token);
  return credentials_.revoke(kind, id);
}

}  // namespace tava::server

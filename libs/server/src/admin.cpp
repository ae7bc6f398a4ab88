#include "tava/server/admin.hpp"

#include <algorithm>

#include "tava/report/preregistration.hpp"
#include "tava/report/report.hpp"
#include "tava/server/events_log.hpp"
#include "tava/server/participants.hpp"
#include "tava/server/protect.hpp"
#include "tava/server/questionnaires.hpp"
#include "tava/server/token_index.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/study.hpp"

namespace tava::server {

Admin::Admin(const study::Experiment& experiment, store::TrialStore& store, const ServiceOptions& options,
             EventHub& events, Credentials& credentials, std::string admin_token)
    : experiment_(experiment),
      store_(store),
      options_(options),
      events_(events),
      credentials_(credentials),
      admin_token_(std::move(admin_token)) {}

namespace {

// The median decision_ms over a participant's choices that carry one; none with fewer than `min_choices`.
std::optional<double> median_decision_ms(const std::vector<store::TrialTimes>& trials, std::size_t min_choices = 5) {
  std::vector<double> ms;
  for (const auto& t : trials) {
    if (t.decision_ms) ms.push_back(*t.decision_ms);
  }
  if (ms.size() < min_choices) return std::nullopt;
  std::sort(ms.begin(), ms.end());
  const std::size_t n = ms.size();
  return n % 2 == 1 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
}

// Who took part, as the exports say (docs/data.md): loadtest, pilot or human.
std::string export_source(const store::ParticipantRecord& p) {
  if (p.source == "loadtest") return p.source;
  return p.pilot ? "pilot" : "human";
}

}  // namespace

void Admin::time_out_silent() {
  if (options_.time_outs)
    store_.time_out(experiment_.study().name, time_out_rule(experiment_.study(), options_.now_ms()));
}

std::map<std::string, Admin::Speed> Admin::speeds() {
  std::map<std::string, Speed> out;
  const auto times = store_.trial_times(experiment_.study().name);
  for (std::size_t i = 0; i < times.size();) {
    std::size_t j = i;
    while (j < times.size() && times[j].participant == times[i].participant) ++j;
    const std::vector<store::TrialTimes> one(times.begin() + static_cast<std::ptrdiff_t>(i),
                                             times.begin() + static_cast<std::ptrdiff_t>(j));
    out[times[i].participant] = {median_answer_gap_ms(one), median_decision_ms(one)};
    i = j;
  }
  return out;
}

// flag_fast (docs/data.md): the median decision time of the participant's choices is below fast_answer_ms.
bool Admin::flag_fast(const Speed& speed) const {
  const int threshold = experiment_.study().testbed.fast_answer_ms;
  return threshold > 0 && speed.decision_ms && *speed.decision_ms < threshold;
}

ParticipantList Admin::participants() {
  time_out_silent();
  const auto all = speeds();
  const auto& testbed = experiment_.study().testbed;
  const int threshold = testbed.fast_answer_ms;
  const auto summaries = summarise_events(store_.study_events(experiment_.study().name));
  ParticipantList out{experiment_.study().name, experiment_.study().sites, threshold, testbed.flag_hidden_s, {}};
  for (const auto& p : store_.participants(experiment_.study().name)) {
    const auto found = all.find(p.id);
    const Speed speed = found == all.end() ? Speed{} : found->second;
    const auto it = summaries.find(p.id);
    const EventSummary events = it == summaries.end() ? EventSummary{} : it->second;
    ListedParticipant listed{participant_summary(experiment_, p),
                             speed.answer_gap_ms,
                             speed.decision_ms,
                             flag_fast(speed),
                             p.tab_conflicts,
                             events.device,
                             events.hidden_s,
                             events.reloads,
                             flag_hidden(testbed, events.hidden_s)};
    out.participants.push_back(std::move(listed));
  }
  return out;
}

TrustHistory Admin::trust(const std::string& participant) {
  const auto p = store_.participant(participant);
  if (!p || p->study != experiment_.study().name)
    throw ServiceError(ErrorCode::not_found, "participant '" + participant + "': unknown");
  const auto trials = store_.trials(p->id);
  TrustHistory out{p->id, {}};
  const study::Schema schema(*experiment_.scenario());
  for (const auto& m : store_.missions(p->id)) {
    TrustMission& mission = out.missions.emplace_back(TrustMission{m.position, m.strategy, m.initial_trust, {}});
    for (const auto& t : trials) {
      if (t.mission != m.position || !t.trust_report) continue;
      study::TrialRow row;
      study::from_json(Json::parse(t.record), row, study::Fields::record, schema);
      TrustSite site{t.site, *t.trust_report, row.trust_estimate, std::nullopt, row.weight_estimates};
      if (schema.paper()) site.health_weight_estimate = row.weight_estimates.at(0);
      mission.sites.push_back(std::move(site));
    }
  }
  return out;
}

ParticipantSummary Admin::exclude(const std::string& participant, bool excluded) {
  const auto p = store_.participant(participant);
  if (!p || p->study != experiment_.study().name)
    throw ServiceError(ErrorCode::not_found, "participant '" + participant + "': unknown");
  store_.set_excluded(p->id, excluded);
  const auto now = store_.participant(p->id);
  publish_participant(events_, experiment_, *now);
  return participant_summary(experiment_, *now);
}

// A timed-out participant continues where they were, with their Latin-square row (their missions so far
// followed it); the place they held may have been given to someone else meanwhile, so the study may then hold
// more than max_participants until others finish (docs/api.md, "Time-outs"). Restoring an active participant
// changes nothing.
ParticipantSummary Admin::restore(const std::string& participant) {
  const auto p = store_.participant(participant);
  if (!p || p->study != experiment_.study().name)
    throw ServiceError(ErrorCode::not_found, "participant '" + participant + "': unknown");
  store_.restore(p->id, options_.now_ms());
  const auto now = store_.participant(p->id);
  publish_participant(events_, experiment_, *now);
  return participant_summary(experiment_, *now);
}

// participants.csv of data.md ("files added by the study instrument"), with the columns the server measures
// so far; every participant of the group, excluded ones too (excluded = 1).
std::string Admin::participants_csv(bool pilot, bool loadtest) {
  const auto columns = participant_columns(experiment_.study());
  std::string out = study::participants_header(columns);
  const auto all = speeds();
  const auto completed = store_.answer_times(experiment_.study().name, answer_kind(Answer::complete));
  const auto summaries = summarise_events(store_.study_events(experiment_.study().name));
  const auto& testbed = experiment_.study().testbed;
  for (const auto& p : store_.participants(experiment_.study().name)) {
    if (p.pilot != pilot || (p.source == "loadtest" && !loadtest)) continue;
    const auto recruitment = recruitment_of(p);
    const auto found = all.find(p.id);
    const Speed speed = found == all.end() ? Speed{} : found->second;
    const auto done = completed.find(p.id);
    const auto it = summaries.find(p.id);
    const EventSummary events = it == summaries.end() ? EventSummary{} : it->second;
    study::ParticipantRow row;
    row.study = experiment_.study().name, row.participant = p.id, row.source = export_source(p);
    row.recruitment_platform = recruitment_platform(recruitment);
    row.pilot = p.pilot ? 1 : 0, row.excluded = p.excluded ? 1 : 0;
    row.study_version = p.study_version;
    row.status = participant_status(p);
    row.started_at = p.created_at, row.completed_at = done != completed.end() ? done->second : "";
    row.device = events.device, row.viewport_width = events.viewport_width;
    row.viewport_height = events.viewport_height;
    row.flag_fast = flag_fast(speed) ? 1 : 0;
    row.median_decision_ms = speed.decision_ms, row.median_answer_gap_ms = speed.answer_gap_ms;
    row.tab_conflicts = p.tab_conflicts;
    row.hidden_s = events.hidden_s, row.reloads = events.reloads;
    row.flag_hidden = flag_hidden(testbed, events.hidden_s) ? 1 : 0;
    const auto answers = participant_cells(experiment_.study(), store_.questionnaire_items(p.id));
    std::vector<std::string> cells;
    for (const auto& c : columns) {
      const auto a = answers.find(c);
      cells.push_back(a == answers.end() ? "" : a->second);
    }
    study::append_csv(out, row, cells);
  }
  return out;
}

std::string Admin::export_header(const std::string& file) const {
  const study::Schema schema(*experiment_.scenario());
  if (file == "missions.csv") return study::missions_header(schema, mission_score_columns(experiment_.study()));
  if (file == "trials.csv") return study::trials_header(schema);
  if (file == "questionnaires.csv") return study::questionnaires_header();
  if (file == "events.csv") return study::events_header();
  throw ServiceError(
      ErrorCode::not_found,
      "export '" + file + "': not one of missions.csv, trials.csv, questionnaires.csv, participants.csv, events.csv");
}

// events.csv (docs/data.md) has the excluded participants' events too (participants.csv says who is excluded).
// The load-test participants only with `loadtest` (?include=loadtest).
std::vector<store::ParticipantRecord> Admin::exported_participants(const std::string& file, bool pilot, bool excluded,
                                                                   bool loadtest) {
  std::vector<store::ParticipantRecord> out;
  for (auto& p : store_.participants(experiment_.study().name)) {
    if ((!p.excluded || excluded || file == "events.csv") && p.pilot == pilot && (p.source != "loadtest" || loadtest))
      out.push_back(std::move(p));
  }
  return out;
}

void Admin::append_rows(std::string& out, const std::string& file, const store::ParticipantRecord& p) {
  if (file == "events.csv") {  // in order of storing
    for (const auto& e : store_.events(p.id)) {
      study::EventRow row{
          experiment_.study().name, e.participant, e.at, e.client_ms, std::nullopt, std::nullopt, e.event, e.detail};
      if (e.mission > 0) row.mission = e.mission;
      if (e.site > 0) row.site = e.site;
      study::append_csv(out, row);
    }
    return;
  }
  const auto score_columns = mission_score_columns(experiment_.study());
  const study::Schema schema(*experiment_.scenario());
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
      study::from_json(Json::parse(m.measures), row, study::Fields::record, schema);
      row.study = experiment_.study().name, row.participant = p.id, row.source = export_source(p),
      row.mission = m.position;
      row.study_version = p.study_version;
      row.strategy = m.strategy;
      row.prior = m.strategy == "aligned" ? "stated-preference" : experiment_.prior_name();
      row.layout_seed = m.layout_seed;
      row.preference = m.preference_weights, row.initial_trust = m.initial_trust;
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
      study::append_csv(out, row, schema, cells);
    }
  } else if (file == "trials.csv") {
    const auto sites = site_events(store_.events(p.id));
    for (const auto& t : store_.trials(p.id)) {
      if (!t.trust_report) continue;
      study::TrialRow row;
      study::from_json(Json::parse(t.record), row, study::Fields::record, schema);
      row.study = experiment_.study().name, row.participant = p.id, row.source = export_source(p),
      row.mission = t.mission;
      row.strategy = strategy(t.mission), row.site = t.site;
      row.after_scan = t.after_scan, row.threat = t.threat;
      row.recommendation = t.recommendation, row.action = t.action, row.trust_report = *t.trust_report;
      row.decision_ms = t.decision_ms;
      const auto at = sites.find({t.mission, t.site});
      const SiteEvents events = at == sites.end() ? SiteEvents{} : at->second;
      row.reloads = events.reloads, row.wait_interrupted = events.wait_interrupted ? 1 : 0;
      row.hidden_ms = events.hidden_ms;
      study::append_csv(out, row, schema);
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

std::string Admin::export_locked(const std::string& file, bool pilot, bool excluded, bool loadtest) {
  std::string out = export_header(file);
  for (const auto& p : exported_participants(file, pilot, excluded, loadtest)) append_rows(out, file, p);
  return out;
}

CsvProducer Admin::export_stream(const std::string& file, bool pilot, bool loadtest) {
  time_out_silent();
  if (file == "participants.csv") {  // one row per participant, from the whole study's events: built whole
    auto whole = std::make_shared<std::string>(participants_csv(pilot, loadtest));
    return [whole, at = std::size_t{0}](std::string& out) mutable {
      const std::size_t n = std::min(kExportPiece, whole->size() - at);
      out.append(*whole, at, n);
      at += n;
      return at < whole->size();
    };
  }
  auto header = std::make_shared<std::string>(export_header(file));
  auto list =
      std::make_shared<std::vector<store::ParticipantRecord>>(exported_participants(file, pilot, false, loadtest));
  return [this, file, header, list, next = std::size_t{0}](std::string& out) mutable {
    if (!header->empty()) out.swap(*header);
    while (next < list->size() && out.size() < kExportPiece) append_rows(out, file, (*list)[next++]);
    return next < list->size();
  };
}

std::string Admin::report(bool pilot, bool loadtest) {
  if (!options_.report) throw ServiceError(ErrorCode::unavailable, "report: not available in this server");
  time_out_silent();
  const std::string missions = export_locked("missions.csv", pilot, false, loadtest),
                    trials = export_locked("trials.csv", pilot, false, loadtest),
                    questionnaires = export_locked("questionnaires.csv", pilot, false, loadtest),
                    participants = participants_csv(pilot, loadtest);
  try {
    report::Tables tables = report::tables_from_csv(missions, trials, questionnaires, participants);
    tables.objectives = report::objectives_of(experiment_.study().task());  // the labels and units of the task
    tables.source =
        "study " + experiment_.study().name + (pilot ? ", pilot participants" : "") + ", exported by tava serve";
    // A study with a [preregistration]: its plan checked, as `tava report --plan` does with tava preregister's.
    const std::string sha = sha256_hex(study::to_toml(experiment_.study(), false));
    tables.plan = report::study_plan(experiment_.study(), sha);
    if (tables.plan->is_null()) tables.plan.reset();
    tables.study_sha256 = sha;
    return options_.report(tables);
  } catch (const InvalidInput& e) {
    throw ServiceError(ErrorCode::unavailable,
                       std::string("report: the data collected so far do not allow it (") + e.what() + ")");
  }
}

CredentialList Admin::credentials(const std::string& kind) {
  return {experiment_.study().name, kind == "agent_key", credentials_.list(kind)};
}

CredentialView Admin::create_credential(const std::string& kind, const CredentialInput& input) {
  return credentials_.create(kind, input);
}

CredentialView Admin::revoke_credential(const std::string& kind, const std::string& id) {
  return credentials_.revoke(kind, id);
}

}  // namespace tava::server

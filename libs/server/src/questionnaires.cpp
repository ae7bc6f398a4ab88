#include "tava/server/questionnaires.hpp"

#include <algorithm>

#include "tava/core/error.hpp"
#include "tava/study/dataset.hpp"

namespace tava::server {

namespace {

bool per_mission(study::Placement p) {
  return p == study::Placement::pre_mission || p == study::Placement::post_mission;
}

// The stored answers of questionnaire `q` (item → response) among `items`, for `mission`.
std::map<std::string, std::string> stored_of(const study::Questionnaire& q,
                                             const std::vector<store::QuestionnaireItem>& items, int mission) {
  std::map<std::string, std::string> out;
  for (const auto& it : items) {
    if (it.instrument == q.id && it.mission == mission) out[it.item] = it.response;
  }
  return out;
}

std::string cell(const std::optional<double>& v) {
  std::string out;
  if (v) study::append_number(out, *v);
  return out;
}

}  // namespace

std::vector<ShownQuestionnaire> shown_questionnaires(const study::Study& study, const std::string& participant,
                                                     int mission) {
  std::vector<ShownQuestionnaire> out;
  for (const auto& q : study.questionnaires) {
    out.push_back({&q, study::item_order(q, participant, per_mission(q.placement) ? mission : 0)});
  }
  return out;
}

std::vector<store::QuestionnaireItem> check_placement(const study::Study& study, study::Placement placement,
                                                      const std::string& participant, int mission,
                                                      const nlohmann::json& answers) {
  const auto list = study.questionnaires_at(placement);
  std::string ids;
  for (const auto* q : list) ids += (ids.empty() ? "" : ", ") + q->id;
  if (!answers.is_object()) {
    throw InvalidInput("questionnaires: must be an object {questionnaire id: answers}");
  }
  for (const auto& [key, value] : answers.items()) {
    if (std::none_of(list.begin(), list.end(), [&, &k = key](const auto* q) { return q->id == k; })) {
      throw InvalidInput("questionnaires: '" + key.substr(0, 40) + "' is not a " +
                         std::string(study::to_string(placement)) + " questionnaire of the study (" +
                         (ids.empty() ? std::string("there are none") : ids) + ")");
    }
  }
  const int at = per_mission(placement) ? mission : 0;
  std::vector<store::QuestionnaireItem> rows;
  for (const auto* q : list) {
    const auto found = answers.find(q->id);
    const nlohmann::json given = found == answers.end() ? nlohmann::json::object() : *found;
    for (const auto& r : study::check_answers(*q, given, study::item_order(*q, participant, at))) {
      if (r.response) rows.push_back({participant, at, q->id, r.item, *r.response, r.position});
    }
  }
  return rows;
}

std::vector<std::string> mission_score_columns(const study::Study& study) {
  static const std::vector<std::string> own{"muir_trust", "reliance_intentions", "workload"};
  std::vector<std::string> out;
  for (const auto& q : study.questionnaires) {
    if (!per_mission(q.placement)) continue;
    for (const auto& s : q.scores) {
      const std::string c = q.column(s);
      if (std::find(own.begin(), own.end(), c) == own.end()) out.push_back(c);
    }
  }
  return out;
}

std::vector<std::string> participant_columns(const study::Study& study) {
  std::vector<std::string> out;
  for (const auto& q : study.questionnaires) {
    if (per_mission(q.placement)) continue;
    for (const auto& it : q.items) out.push_back(q.id + "_" + it.id);
    for (const auto& s : q.scores) out.push_back(q.column(s));
  }
  return out;
}

std::map<std::string, std::optional<double>> mission_scores(const study::Study& study,
                                                            const std::vector<store::QuestionnaireItem>& items,
                                                            int mission) {
  std::map<std::string, std::optional<double>> out;
  for (const auto& q : study.questionnaires) {
    if (!per_mission(q.placement)) continue;
    const auto stored = stored_of(q, items, mission);
    if (stored.empty()) continue;  // not answered (yet)
    for (auto& [column, value] : study::scores(q, study::stored_answers(q, stored))) out[column] = value;
  }
  return out;
}

std::map<std::string, std::string> participant_cells(const study::Study& study,
                                                     const std::vector<store::QuestionnaireItem>& items) {
  std::map<std::string, std::string> out;
  for (const auto& q : study.questionnaires) {
    if (per_mission(q.placement)) continue;
    const auto stored = stored_of(q, items, 0);
    for (const auto& [item, response] : stored) out[q.id + "_" + item] = response;
    if (stored.empty()) continue;
    for (const auto& [column, value] : study::scores(q, study::stored_answers(q, stored))) out[column] = cell(value);
  }
  return out;
}

}  // namespace tava::server

// The study's questionnaires in the participant flow (docs/questionnaires.md): what the page gets to render,
// the answers of one placement checked against the definitions, and their scores for the exports.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tava/server/results.hpp"
#include "tava/store/trial_store.hpp"
#include "tava/study/study.hpp"

namespace tava::server {

// Every questionnaire of the study as the page renders it, the items in the participant's order for `mission`
// (the current one; pre-experiment and end questionnaires use mission 0).
std::vector<ShownQuestionnaire> shown_questionnaires(const study::Study& study, const std::string& participant,
                                                     int mission);

// The answers of every questionnaire of `placement`: `answers` = {questionnaire id: answers} (a questionnaire
// without a key is an empty answer, valid when all its items are optional). Throws InvalidInput naming the
// questionnaire and item for anything the definitions do not accept (an unknown id included). The rows to
// store, one per answered item, tied to `mission` (0 for pre-experiment and end).
std::vector<store::QuestionnaireItem> check_placement(const study::Study& study, study::Placement placement,
                                                      const std::string& participant, int mission,
                                                      const nlohmann::json& answers);

// The data columns of the per-mission scores beyond missions.csv's own, and of participants.csv's
// questionnaire items and scores, in study order.
std::vector<std::string> mission_score_columns(const study::Study& study);
std::vector<std::string> participant_columns(const study::Study& study);

// The scores of one participant's stored items: for one mission (pre- and post-mission questionnaires) or for
// mission 0 (pre-experiment and end: items and scores, as participants.csv cells). By column; "" = empty.
std::map<std::string, std::optional<double>> mission_scores(const study::Study& study,
                                                            const std::vector<store::QuestionnaireItem>& items,
                                                            int mission);
std::map<std::string, std::string> participant_cells(const study::Study& study,
                                                     const std::vector<store::QuestionnaireItem>& items);

}  // namespace tava::server

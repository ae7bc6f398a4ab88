// Questionnaires of a study: defined in the study file ([[questionnaire]] tables; the presets carry the
// paper's battery, battery.cpp), shown by the browser testbed, checked and scored by the experiment server.
// One definition is the only source of every text, response range and score (docs/data.md).
//
// Responses are JSON values: a number for likert (an integer 1..points), slider and number items, a string
// for choice (one of the options) and text items. Scores reverse-code an item before use: likert x → points+1−x,
// slider/number x → min+max−x.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tava/core/rng.hpp"

namespace tava::study {

// Where a questionnaire appears: once before the first mission, before / after each mission, or at the end.
enum class Placement { pre_experiment, pre_mission, post_mission, end };
std::string_view to_string(Placement placement);
std::optional<Placement> placement_from_string(std::string_view name);

enum class ResponseType { likert, slider, choice, number, text };
std::string_view to_string(ResponseType type);
std::optional<ResponseType> response_type_from_string(std::string_view name);

struct QuestionnaireItem {
  std::string id;  // [a-z][a-z0-9_]*, unique in the questionnaire
  std::string text;
  ResponseType type = ResponseType::likert;
  int points = 7;                    // likert: the number of points (2..11), answered 1..points
  std::vector<std::string> anchors;  // likert: the two end labels or one per point; slider: the two end labels
  double min = 0.0, max = 100.0;     // slider and number: the range
  double step = 1.0;                 // slider: the answer is min + k·step; number: 0 = any value, else a multiple
  std::vector<std::string> options;  // choice: the options, in the order shown
  int max_length = 500;              // text: at most this many bytes
  bool reverse = false;              // likert, slider, number: reverse-coded in the scores
  bool required = true;
  [[nodiscard]] bool numeric() const { return type != ResponseType::choice && type != ResponseType::text; }
};

// A score of a questionnaire: the mean or the sum of some of its (numeric) items, after reverse coding.
struct QuestionnaireScore {
  std::string id;                  // [a-z][a-z0-9_]*; the data column is `<questionnaire>_<id>` unless `column`
  std::vector<std::string> items;  // empty: every numeric item
  enum class Method { mean, sum } method = Method::mean;
  std::string column;  // the missions.csv / participants.csv column it fills; "" = `<questionnaire>_<id>`
};

struct Questionnaire {
  std::string id;  // [a-z][a-z0-9_]*, unique in the study
  std::string title, intro;
  Placement placement = Placement::post_mission;
  bool randomize = false;    // items in an order drawn per participant (seeded, reproducible, stored)
  std::string source;        // the citation of the wording
  bool placeholder = false;  // the wording is not the published one: `tava serve` names it at start
  std::vector<QuestionnaireItem> items;
  std::vector<QuestionnaireScore> scores;

  [[nodiscard]] const QuestionnaireItem* item(std::string_view id) const;
  [[nodiscard]] std::string column(const QuestionnaireScore& score) const;
  // Throws InvalidInput naming `where` (e.g. "questionnaire.muir") and the bad key.
  void validate(const std::string& where) const;
};

// The order a participant sees the items in: indices into `items`; the identity unless `randomize`, else a
// shuffle drawn from (participant, questionnaire id, mission): the same after every restart.
std::vector<int> item_order(const Questionnaire& q, std::string_view participant, int mission);

// One checked answer of an item: the response as questionnaires.csv stores it (numbers in the CSVs' format),
// its number for numeric items, and the 1-based position it was shown at.
struct ItemResponse {
  std::string item;
  std::optional<std::string> response;  // none: an optional item left unanswered
  std::optional<double> value;          // numeric items
  int position = 0;
};

// Checks the answers of one questionnaire: an object {item id: response} or a list of responses in definition
// order. Throws InvalidInput naming `questionnaire.item`, the value and what it accepts: unknown items, missing
// required ones, wrong types, out of range, off the step, not an option, too long. Returns one entry per item,
// in definition order, positions from `order` (item_order).
std::vector<ItemResponse> check_answers(const Questionnaire& q, const nlohmann::json& answers,
                                        const std::vector<int>& order);

// The answers of `q` as the server stored them (item id → response text, as check_answers wrote it), for
// scores(); an item missing from `stored` is unanswered.
std::vector<ItemResponse> stored_answers(const Questionnaire& q, const std::map<std::string, std::string>& stored);

// The scores (by column), from checked answers; a score with an unanswered item is none.
std::map<std::string, std::optional<double>> scores(const Questionnaire& q, const std::vector<ItemResponse>& answers);

// Valid answers to every item of `q` ({item id: answer}), drawn from `rng`: what the load tester and the tests
// send for a questionnaire they do not know.
nlohmann::json sample_answers(const Questionnaire& q, Rng& rng);

// The definition as the page renders it (GET /api/state): {id, title, intro, placement, items: [...] in `order`}.
nlohmann::json to_json(const Questionnaire& q, const std::vector<int>& order);

// The paper's battery (Bhat et al., HRI 2024, "Pre-experiment Measures" and "Measures"): demographics, Mini-IPIP
// personality, propensity to trust automation (pre-experiment); Muir's trust, reliance intentions, NASA-TLX
// (post-mission). Study::questionnaires of the presets.
const std::vector<Questionnaire>& paper_battery();

}  // namespace tava::study

// The rows of data.md (libs/study dataset.hpp): every column of every row type through JSON and CSV and back,
// the headers as data.md has them, and the keys of the JSON the experiment server stores.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <type_traits>

#include "tava/stats/csv.hpp"
#include "tava/study/dataset.hpp"

namespace {

using namespace tava;

// A row whose every column holds a value of its own (strings with a comma and a quote, for the quoting).
// A per-objective column holds one value per objective; weights sum to 1 (the paper's files name only the first).
template <class Row>
Row distinct_row(const study::Schema& schema = {}) {
  Row row;
  int k = 0;
  for (const auto& c : study::columns(row)) {
    ++k;
    std::visit(
        [&](auto member) {
          auto& v = row.*member;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::vector<double>>) {
            const int m = static_cast<int>(schema.objectives().size());
            const bool weights = c.per != study::PerObjective::end && c.per != study::PerObjective::amount;
            v.clear();
            double rest = 1.0;
            for (int j = 0; j + 1 < m; ++j) rest -= v.emplace_back(weights ? (k + j) / 64.0 : k + j + 0.5);
            v.push_back(weights ? rest : k + m + 0.5);
          } else if constexpr (std::is_same_v<V, std::string>)
            v = "v" + std::to_string(k) + ",\"" + std::string(c.name) + "\"";
          else if constexpr (std::is_same_v<V, int> || std::is_same_v<V, std::optional<int>>)
            v = 100 + k;
          else if constexpr (std::is_same_v<V, unsigned long long>)
            v = 9007199254740993ULL + static_cast<unsigned>(k);
          else
            v = k + 0.125;
        },
        c.member);
  }
  return row;
}

template <class Row>
Row without_optionals(Row row) {
  for (const auto& c : study::columns(row)) {
    std::visit(
        [&](auto member) {
          auto& v = row.*member;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::optional<double>> || std::is_same_v<V, std::optional<int>>) v.reset();
        },
        c.member);
  }
  return row;
}

template <class Row>
void expect_json_round_trip(const Row& row) {
  Row back;
  study::from_json(study::to_json(row), back);
  EXPECT_TRUE(back == row) << study::to_json(row).dump();
}

template <class Row>
void expect_json_round_trip(const Row& row, const study::Schema& schema) {
  Row back;
  study::from_json(study::to_json(row, study::Fields::all, schema), back, study::Fields::all, schema);
  EXPECT_TRUE(back == row) << study::to_json(row, study::Fields::all, schema).dump();
}

template <class Row>
std::size_t column_count(const study::Schema& schema) {
  std::size_t n = 0;
  for (const auto& c : study::columns(Row{}))
    n += c.per == study::PerObjective::none ? 1 : column_names(c.per, schema).size();
  return n;
}

template <class Row>
void append_line(std::string& text, const Row& row, const study::Schema& schema) {
  if constexpr (std::is_same_v<Row, study::MissionRow> || std::is_same_v<Row, study::TrialRow>)
    study::append_csv(text, row, schema);
  else
    study::append_csv(text, row);
}

// The CSV line read back with the report's reader: every column's field, by header name, is its value.
template <class Row>
void expect_csv_round_trip(const Row& row, const std::string& header, const study::Schema& schema = {}) {
  std::string text = header;
  append_line(text, row, schema);
  const stats::CsvTable table = stats::parse_csv(text, "rows");
  ASSERT_EQ(table.num_rows(), 1u);
  ASSERT_EQ(table.num_columns(), column_count<Row>(schema));
  for (const auto& c : study::columns(row)) {
    std::visit(
        [&](auto member) {
          const auto& v = row.*member;
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::vector<double>>) {
            const auto names = study::column_names(c.per, schema);
            for (std::size_t j = 0; j < names.size(); ++j) {
              if (j < v.size())
                EXPECT_EQ(table.number(0, table.column(names[j])), v[j]) << names[j];
              else
                EXPECT_TRUE(table.is_missing(0, table.column(names[j]))) << names[j];
            }
            return;
          }
          const std::size_t col = table.column(c.name);
          if constexpr (std::is_same_v<V, std::vector<double>>) {
          } else if constexpr (std::is_same_v<V, std::string>)
            EXPECT_EQ(table.at(0, col), v) << c.name;
          else if constexpr (std::is_same_v<V, std::optional<double>> || std::is_same_v<V, std::optional<int>>) {
            if (v)
              EXPECT_EQ(table.number(0, col), static_cast<double>(*v)) << c.name;
            else
              EXPECT_TRUE(table.is_missing(0, col)) << c.name;
          } else if constexpr (std::is_same_v<V, unsigned long long>) {
            EXPECT_EQ(std::stoull(table.at(0, col)), v) << c.name;
          } else {
            EXPECT_EQ(table.number(0, col), static_cast<double>(v)) << c.name;
          }
        },
        c.member);
  }
}

template <class Row>
std::set<std::string> record_keys() {
  std::set<std::string> out;
  const nlohmann::json record = study::to_json(distinct_row<Row>(), study::Fields::record);
  for (const auto& [key, value] : record.items()) out.insert(key);
  return out;
}

TEST(Rows, EveryColumnThroughJsonAndBack) {
  expect_json_round_trip(distinct_row<study::MissionRow>());
  expect_json_round_trip(distinct_row<study::TrialRow>());
  expect_json_round_trip(distinct_row<study::QuestionnaireRow>());
  expect_json_round_trip(distinct_row<study::ParticipantRow>());
  expect_json_round_trip(distinct_row<study::EventRow>());
  expect_json_round_trip(without_optionals(distinct_row<study::ParticipantRow>()));
  expect_json_round_trip(without_optionals(distinct_row<study::EventRow>()));
  expect_json_round_trip(without_optionals(distinct_row<study::MissionRow>()));
  expect_json_round_trip(without_optionals(distinct_row<study::TrialRow>()));
  expect_json_round_trip(without_optionals(distinct_row<study::QuestionnaireRow>()));
}

TEST(Rows, EveryColumnThroughCsvAndBack) {
  expect_csv_round_trip(distinct_row<study::MissionRow>(), study::missions_header());
  expect_csv_round_trip(distinct_row<study::TrialRow>(), study::trials_header());
  expect_csv_round_trip(distinct_row<study::QuestionnaireRow>(), study::questionnaires_header());
  expect_csv_round_trip(distinct_row<study::ParticipantRow>(), study::participants_header());
  expect_csv_round_trip(distinct_row<study::EventRow>(), study::events_header());
  expect_csv_round_trip(without_optionals(distinct_row<study::EventRow>()), study::events_header());
  expect_csv_round_trip(without_optionals(distinct_row<study::MissionRow>()), study::missions_header());
  expect_csv_round_trip(without_optionals(distinct_row<study::TrialRow>()), study::trials_header());
  expect_csv_round_trip(without_optionals(distinct_row<study::QuestionnaireRow>()), study::questionnaires_header());
}

// data.md, "Scenarios beyond the paper": one column per objective, named after its id, in the task's order.
TEST(Rows, ATasksObjectivesGetAColumnEach) {
  const study::Schema three({"health", "time", "battery"});
  EXPECT_FALSE(three.paper());
  EXPECT_TRUE(study::Schema().paper());
  EXPECT_EQ(
      study::missions_header(three),
      "study,participant,source,mission,strategy,prior,layout_seed,sites,preference_health,preference_time,"
      "preference_battery,initial_trust,average_trust,end_trust,agreements,end_health,end_time,end_battery,"
      "performance,muir_trust,reliance_intentions,workload,estimated_health_weight,estimated_time_weight,"
      "estimated_battery_weight,true_health_weight,true_time_weight,true_battery_weight,study_version,true_alpha0,"
      "true_beta0,true_v_s,true_v_f,true_kappa\n");
  EXPECT_EQ(
      study::trials_header(three),
      "study,participant,source,mission,strategy,site,prior_threat,after_scan,threat,recommendation,action,agreed,"
      "success,trust_report,trust_estimate,health_weight_estimate,time_weight_estimate,battery_weight_estimate,"
      "alpha0,beta0,v_s,v_f,health,time,battery,decision_ms,trust_fit_converged,reloads,wait_interrupted,hidden_ms\n");
  expect_json_round_trip(distinct_row<study::MissionRow>(three), three);
  expect_json_round_trip(distinct_row<study::TrialRow>(three), three);
  expect_csv_round_trip(distinct_row<study::MissionRow>(three), study::missions_header(three), three);
  expect_csv_round_trip(distinct_row<study::TrialRow>(three), study::trials_header(three), three);
  // Two objectives other than the paper's: both weights are columns.
  const study::Schema two({"health", "wear"});
  EXPECT_NE(study::missions_header(two).find(",preference_health,preference_wear,"), std::string::npos);
  EXPECT_NE(study::missions_header(two).find(",end_health,end_wear,"), std::string::npos);
  // A human's row has no true weights: empty cells, no JSON keys, and read back as none.
  study::MissionRow human = distinct_row<study::MissionRow>(three);
  human.true_weights.clear();
  expect_json_round_trip(human, three);
  EXPECT_FALSE(study::to_json(human, study::Fields::all, three).contains("true_time_weight"));
}

TEST(Rows, HeadersAreThoseOfDataMd) {
  EXPECT_EQ(
      study::missions_header(),
      "study,participant,source,mission,strategy,prior,layout_seed,sites,preference_health,initial_trust,"
      "average_trust,end_trust,agreements,end_health,time_used_s,performance,muir_trust,reliance_intentions,"
      "workload,estimated_health_weight,true_health_weight,study_version,true_alpha0,true_beta0,true_v_s,true_v_f,"
      "true_kappa\n");
  EXPECT_EQ(
      study::trials_header(),
      "study,participant,source,mission,strategy,site,prior_threat,after_scan,threat,recommendation,action,agreed,"
      "success,trust_report,trust_estimate,health_weight_estimate,alpha0,beta0,v_s,v_f,health,time_s,decision_ms,"
      "trust_fit_converged,reloads,wait_interrupted,hidden_ms\n");
  EXPECT_EQ(study::questionnaires_header(), "study,participant,mission,strategy,instrument,item,response,position\n");
  EXPECT_EQ(study::participants_header(),
            "study,participant,source,recruitment_platform,pilot,excluded,status,started_at,completed_at,device,"
            "viewport_width,viewport_height,flag_fast,hidden_s,reloads,flag_hidden,median_decision_ms,"
            "median_answer_gap_ms,tab_conflicts,study_version\n");
  EXPECT_EQ(study::events_header(), "study,participant,at,client_ms,mission,site,event,detail\n");
}

TEST(Rows, CsvLineOfAKnownRow) {
  study::QuestionnaireRow q{"exp2", "p-1", std::nullopt, "", "demographics", "age", "31", std::nullopt};
  std::string out;
  study::append_csv(out, q);
  q.mission = 2, q.strategy = "aligned", q.instrument = "muir", q.item = "muir_1", q.response = "say \"yes\", twice";
  study::append_csv(out, q);
  EXPECT_EQ(out, "exp2,p-1,,,demographics,age,31,\nexp2,p-1,2,aligned,muir,muir_1,\"say \"\"yes\"\", twice\",\n");
}

// A study's own columns: after missions.csv's columns, before participants.csv's data-quality flags.
TEST(Rows, AStudysOwnColumnsGoWhereDataMdPutsThem) {
  const std::string m = study::missions_header(study::Schema{}, {"tlx_mental", "mood_calm"});
  EXPECT_EQ(m.substr(m.size() - 33), ",true_kappa,tlx_mental,mood_calm\n");
  std::string line;
  study::append_csv(line, study::MissionRow{}, study::Schema{}, {"55", ""});
  EXPECT_EQ(line.substr(line.size() - 6), ",,55,\n");
  EXPECT_EQ(std::count(line.begin(), line.end(), ','), std::count(m.begin(), m.end(), ','));
  const std::string p = study::participants_header({"demographics_age", "demographics_nationality"});
  EXPECT_NE(p.find(",demographics_age,demographics_nationality,flag_fast"), std::string::npos) << p;
  line.clear();
  study::ParticipantRow row;
  row.flag_fast = 1;
  study::append_csv(line, row, {"31", "Dutch, German"});
  EXPECT_NE(line.find(",31,\"Dutch, German\",1"), std::string::npos) << line;
  EXPECT_EQ(study::missions_header(study::Schema{}), study::missions_header());
}

// The server stores these keys per trial and per mission; databases hold them, so they may not change.
TEST(Rows, RecordColumnsAreTheStoredKeys) {
  EXPECT_EQ(record_keys<study::TrialRow>(),
            (std::set<std::string>{"prior_threat", "success", "agreed", "trust_estimate", "health_weight_estimate",
                                   "alpha0", "beta0", "v_s", "v_f", "health", "time_s", "trust_fit_converged"}));
  EXPECT_EQ(record_keys<study::MissionRow>(),
            (std::set<std::string>{"sites", "average_trust", "end_trust", "agreements", "end_health", "time_used_s",
                                   "performance", "estimated_health_weight", "muir_trust", "reliance_intentions",
                                   "workload"}));
  EXPECT_TRUE(record_keys<study::QuestionnaireRow>().empty());
  EXPECT_TRUE(record_keys<study::ParticipantRow>().empty());
  EXPECT_TRUE(record_keys<study::EventRow>().empty());
}

TEST(Rows, ARecordMissingAColumnIsAnError) {
  nlohmann::json record = study::to_json(distinct_row<study::TrialRow>(), study::Fields::record);
  record.erase("alpha0");
  study::TrialRow row;
  EXPECT_THROW(study::from_json(record, row, study::Fields::record), nlohmann::json::out_of_range);
}

}  // namespace

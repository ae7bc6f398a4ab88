// The codebook of every CSV tava writes: each column's name, Table Schema type, unit, description, allowed
// values or range and missing value. The files of data.md take theirs from their column tables (dataset.hpp);
// the others (power, calibration, report files) are listed here. From the same tables: the `datapackage.json`
// (Frictionless Data Package, one Table Schema per CSV) beside every output folder and export, and the column
// lists of docs/data.md (`tava codebook`).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tava/study/dataset.hpp"

namespace tava::study {

struct FieldDoc {
  std::string name;
  std::string type;  // Table Schema: string, integer, number, datetime, object
  std::string unit, description;
  std::optional<double> minimum, maximum;
  std::vector<std::string> values;  // the allowed values (enum); empty: any
  bool required = false;            // never empty
  bool operator==(const FieldDoc&) const = default;
};

struct TableDoc {
  std::string file;  // "missions.csv"
  std::string description;
  std::vector<FieldDoc> fields;  // in the file's column order
};

// A study's own column of missions.csv or participants.csv (a questionnaire's item or score, docs/data.md).
struct ExtraColumn {
  std::string name;
  bool score = true;  // a score (number); false: an item's raw answer (text)
};

// The files of data.md under a schema, with a study's own columns where their writers put them.
TableDoc missions_codebook(const Schema& schema = {}, const std::vector<std::string>& scores = {});
TableDoc trials_codebook(const Schema& schema = {});
TableDoc questionnaires_codebook();
TableDoc participants_codebook(const std::vector<ExtraColumn>& extra = {});
TableDoc events_codebook();
// `tava power` / `tava simulate --replications`: the strategy pairs' names ("a vs b") as the study has them.
TableDoc power_codebook(const std::vector<std::string>& strategy_pairs);
TableDoc replications_codebook(std::size_t strategy_pairs);
// `tava sweep`: one column per varied study-file key.
TableDoc sweep_codebook(const std::vector<std::string>& keys);
// `tava calibrate`.
TableDoc fit_codebook();
TableDoc parameters_codebook();
TableDoc profiles_codebook();
TableDoc validation_codebook();
// `tava report` and the admin report: table1.csv / objectives.csv (their strategies), participants.csv.
TableDoc report_measures_codebook(const std::string& file, const std::vector<std::string>& strategies);
TableDoc report_participants_codebook(const std::string& file = "participants.csv");

// Every file's codebook under the paper's schema (the study's own columns left out; the report's files under
// report/): docs/data.md's tables.
std::vector<TableDoc> all_codebooks();

// The Frictionless Data Package of a folder: one tabular data resource per table (path = its file), each with
// its Table Schema (missing value: the empty cell). `properties` are added at the top (title, …).
nlohmann::json datapackage(const std::string& name, const std::vector<TableDoc>& tables,
                           const nlohmann::json& properties = nlohmann::json::object());
// Writes datapackage.json into `dir` (atomically).
void write_datapackage(const std::string& dir, const std::string& name, const std::vector<TableDoc>& tables,
                       const nlohmann::json& properties = nlohmann::json::object());

// A table's codebook as a Markdown table (column, type, unit, allowed, meaning).
std::string codebook_markdown(const TableDoc& table);
// `text` (docs/data.md) with every block between "<!-- codebook FILE -->" and "<!-- /codebook -->" replaced by
// FILE's Markdown table from `tables`; InvalidInput naming the file for a block whose FILE is unknown or an
// unclosed block.
std::string update_codebook_blocks(const std::string& text, const std::vector<TableDoc>& tables);

}  // namespace tava::study

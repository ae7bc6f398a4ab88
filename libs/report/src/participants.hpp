// The participants table of one study (data.md's participants.csv): N and every questionnaire column of the
// pre-experiment and end questionnaires (`<questionnaire>_<item>` / `<questionnaire>_<score>`, the columns
// between viewport_height and flag_fast), each summarised by what its answers are: numbers → n, mean ± SD
// (n − 1), range; texts → the counts of each value; free text → only how many answered.
#pragma once

#include <cstddef>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "tava/stats/csv.hpp"
#include "tava/stats/rm_anova.hpp"
#include "tava/stats/table.hpp"

namespace tava::report::detail {

struct Characteristic {
  enum class Kind { numeric, categorical, free_text };
  std::string column, label;
  Kind kind = Kind::numeric;
  std::size_t n = 0;                                        // non-empty answers
  double mean = 0, sd = 0, min = 0, max = 0;                // numeric; sd undefined (NaN) for n = 1
  std::vector<std::pair<std::string, std::size_t>> counts;  // categorical: most frequent first, ties by value
};

struct ParticipantsTable {
  std::string study;
  std::size_t n = 0;                 // participants of the study's missions.csv rows
  std::vector<Characteristic> rows;  // age, gender first when present, then the file's order
  std::vector<std::string> notes;
};

// The table of `people` (the participant ids with a mission row in the study's missions.csv); `study` selects
// participants.csv's rows by its study column when `by_study`. Throws stats::DataError naming the row when a
// participant appears twice.
ParticipantsTable participants_table(const stats::CsvTable& participants, const std::string& study, bool by_study,
                                     const std::set<std::string>& people);

// "N = 24; age 21.38 ± 2.30 (range 18–27); gender: female 12, male 12" — the results text's line.
std::string participants_sentence(const ParticipantsTable& t);

stats::TextTable participants_text_table(const ParticipantsTable& t);
// One CSV for every study: study, column, label, kind, n, mean, sd, min, max, value, count.
std::string participants_csv(const std::vector<ParticipantsTable>& tables);

// Machine-readable: 10 significant digits; "inf"/"-inf"; empty when undefined (the CSV outputs).
std::string plain(const stats::Value& v);

}  // namespace tava::report::detail

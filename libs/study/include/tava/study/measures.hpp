// The dependent measures of the paper's Table 1, each a column of missions.csv (data.md), defined once: the
// report analyses all of them, `tava simulate` summarises and `tava power` tests the simulated ones.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tava/study/dataset.hpp"

namespace tava::study {

struct Measure {
  std::string_view column;  // in missions.csv
  std::string_view label;   // as Table 1 prints it
  bool simulated;           // filled for simulated participants too (false: questionnaires, humans only)
  std::optional<double> (*value)(const MissionRow& row);  // nullopt when the row has no value
};

// The measures in the order of the paper's Table 1.
std::span<const Measure> table1_measures();
// The columns of the simulated measures, in Table 1 order (average_trust, end_trust, agreements, performance).
const std::vector<std::string>& simulated_measures();
// The measure of a column; InvalidInput when there is none.
const Measure& measure(std::string_view column);

}  // namespace tava::study

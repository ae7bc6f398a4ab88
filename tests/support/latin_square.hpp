// The row rule of the Latin-square assignment, for tests that enrol participants in a store directly (the
// store takes the rule as an argument): the least-filled row, the lowest index among ties — the rule of
// tava::server::least_filled_row (service.hpp), which the server tests use through the service.
#pragma once

#include <algorithm>
#include <vector>

namespace tava::test {

inline int least_filled_row(const std::vector<int>& counts) {
  return static_cast<int>(std::min_element(counts.begin(), counts.end()) - counts.begin());
}

}  // namespace tava::test

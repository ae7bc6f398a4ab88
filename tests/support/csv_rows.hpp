// A CSV export's rows as {column: cell}, read by libs/stats' RFC 4180 reader (quoted cells included): what the
// server tests compare exports by.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "tava/stats/csv.hpp"

namespace tava::test {

inline std::vector<std::map<std::string, std::string>> rows_of(const std::string& csv) {
  const stats::CsvTable table = stats::parse_csv(csv, "the export");
  std::vector<std::map<std::string, std::string>> out;
  for (std::size_t r = 0; r < table.num_rows(); ++r) {
    std::map<std::string, std::string> row;
    for (std::size_t c = 0; c < table.num_columns(); ++c) row[table.header()[c]] = table.at(r, c);
    out.push_back(std::move(row));
  }
  return out;
}

}  // namespace tava::test

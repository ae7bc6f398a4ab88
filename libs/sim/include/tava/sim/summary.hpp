// The summary `tava simulate` prints: mean ± SD per strategy of the simulated measures of Table 1
// (study::simulated_measures()), accumulated mission by mission in participant order.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "tava/study/dataset.hpp"

namespace tava::sim {

class MeasureSummary {
 public:
  struct Cell {
    long n = 0;
    double mean = 0.0, sd = 0.0;  // sd: n − 1 denominator, 0 for n < 2
  };
  void add(const study::MissionRow& row);
  // The strategies in order of first appearance.
  [[nodiscard]] const std::vector<std::string>& strategies() const { return order_; }
  // One cell per measure of study::simulated_measures(), in that order.
  [[nodiscard]] std::vector<Cell> cells(const std::string& strategy) const;

 private:
  struct Welford {
    long n = 0;
    double mean = 0.0, m2 = 0.0;
    void add(double x);
  };
  std::map<std::string, std::vector<Welford>> by_strategy_;
  std::vector<std::string> order_;
};

}  // namespace tava::sim

#include "tava/sim/summary.hpp"

#include <cmath>

#include "tava/study/measures.hpp"

namespace tava::sim {

void MeasureSummary::Welford::add(double x) {
  ++n;
  const double d = x - mean;
  mean += d / static_cast<double>(n);
  m2 += d * (x - mean);
}

void MeasureSummary::add(const study::MissionRow& row) {
  const auto& measures = study::simulated_measures();
  auto& acc = by_strategy_[row.strategy];
  if (acc.empty()) order_.push_back(row.strategy);
  acc.resize(measures.size());
  for (std::size_t k = 0; k < measures.size(); ++k) acc[k].add(study::measure(measures[k]).value(row).value_or(0.0));
}

std::vector<MeasureSummary::Cell> MeasureSummary::cells(const std::string& strategy) const {
  std::vector<Cell> out;
  for (const auto& w : by_strategy_.at(strategy)) {
    out.push_back({w.n, w.mean, w.n > 1 ? std::sqrt(w.m2 / static_cast<double>(w.n - 1)) : 0.0});
  }
  return out;
}

}  // namespace tava::sim

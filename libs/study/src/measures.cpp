#include "tava/study/measures.hpp"

#include <array>

#include "tava/core/error.hpp"

namespace tava::study {

namespace {

const std::array<Measure, 7> kTable1 = {{
    {"average_trust", "Average trust", true,
     [](const MissionRow& r) -> std::optional<double> { return r.average_trust; }},
    {"end_trust", "End-of-mission trust", true,
     [](const MissionRow& r) -> std::optional<double> { return r.end_trust; }},
    {"muir_trust", "Muir trust (0–100)", false, [](const MissionRow& r) { return r.muir_trust; }},
    {"agreements", "Agreements", true,
     [](const MissionRow& r) -> std::optional<double> { return static_cast<double>(r.agreements); }},
    {"reliance_intentions", "Reliance intentions (1–7)", false,
     [](const MissionRow& r) { return r.reliance_intentions; }},
    {"workload", "Workload (NASA-TLX, 0–100)", false, [](const MissionRow& r) { return r.workload; }},
    {"performance", "Performance", true, [](const MissionRow& r) -> std::optional<double> { return r.performance; }},
}};

}  // namespace

std::span<const Measure> table1_measures() {
  return kTable1;
}

const std::vector<std::string>& simulated_measures() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> out;
    for (const auto& m : kTable1) {
      if (m.simulated) out.emplace_back(m.column);
    }
    return out;
  }();
  return columns;
}

const Measure& measure(std::string_view column) {
  for (const auto& m : kTable1) {
    if (m.column == column) return m;
  }
  throw InvalidInput("measure '" + std::string(column) + "': not a column of Table 1");
}

}  // namespace tava::study

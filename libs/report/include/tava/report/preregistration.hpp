// The report's Preregistration section (`tava report --plan plan.json`): each hypothesis of `tava preregister`'s
// plan with its test and verdict from the report's results, and every deviation of the data from the plan
// flagged: another study definition (SHA-256), another N, exclusions beyond the plan's rules.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tava/report/report.hpp"

namespace tava::report {

// What the data folder says about itself.
struct PlanData {
  std::optional<std::string> study_sha256;  // of its study definition's stored form; none: no study.toml
  // Participants excluded without a flag of the plan's rules, and participants with such a flag not excluded
  // (participants.csv; empty without one).
  std::vector<std::string> excluded_beyond_rules, flagged_not_excluded;
  bool participants_file = false;
};

struct PlanCheck {
  std::string markdown;  // "## Preregistration" …
  nlohmann::json json;   // {"hypotheses": [...], "deviations": [...]}
  std::vector<std::string> deviations;
};

// InvalidInput naming the key when `plan` is not a plan of tava preregister.
PlanCheck check_plan(const nlohmann::json& plan, const Report& report, const PlanData& data);

}  // namespace tava::report

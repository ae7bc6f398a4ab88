// The report's Preregistration section (`tava report --plan plan.json`): each hypothesis of `tava preregister`'s
// plan with its test and verdict from the report's results, and every deviation of the data from the plan
// flagged: another study definition (SHA-256), another N, exclusions beyond the plan's rules.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tava/report/report.hpp"
#include "tava/stats/csv.hpp"

namespace tava::study {
struct Study;
}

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

// PlanData of the data: the definition's SHA-256 and, from participants.csv (when there is one), who is excluded
// without a flag of the plan's rules (analysis.exclusions) and who has one but is not excluded.
PlanData plan_data(const nlohmann::json& plan, const std::optional<std::string>& study_sha256,
                   const std::optional<stats::CsvTable>& participants);

// The keys check_plan reads, from a study's [preregistration] (no power: that is tava preregister's simulation);
// null when the study has no hypothesis. study_sha256: of its stored form (study::to_toml(study, false)).
nlohmann::json study_plan(const study::Study& study, const std::string& study_sha256);

// The check added to `report`: a Preregistration section at the end of report.md and report.html, the files
// preregistration.md and preregistration.json, and Report::preregistration.
void add_plan_check(Report& report, const PlanCheck& check);

}  // namespace tava::report

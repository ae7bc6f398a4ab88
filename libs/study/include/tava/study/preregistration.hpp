// The study file's [preregistration] table: the hypotheses (measure, contrast, direction), α, the planned N,
// the stopping rule and the exclusion rules that `tava preregister` writes into plan.json / plan.md and that
// `tava report --plan` checks the data against (docs/stats.md, "Preregistration").
#pragma once

#include <string>
#include <vector>

namespace tava::study {

struct Hypothesis {
  std::string id;         // "H1"
  std::string measure;    // a missions.csv column analysed by the report (a Table 1 measure or a score)
  std::string contrast;   // "omnibus" (the rm-ANOVA over the strategies) or "<strategy> vs <strategy>"
  std::string direction;  // "two-sided", or for a pair "greater" / "less": the first strategy's mean than the second's
  bool operator==(const Hypothesis&) const = default;
};

struct Preregistration {
  std::vector<Hypothesis> hypotheses;
  int participants = 0;  // the planned N; 0: none planned
  double alpha = 0.05;
  std::string stopping_rule;
  // The participants.csv flags (flag_fast, flag_hidden) that exclude a participant; an exclusion of anyone
  // without one is a deviation.
  std::vector<std::string> exclusions;
  [[nodiscard]] bool empty() const { return hypotheses.empty() && participants == 0; }
  bool operator==(const Preregistration&) const = default;
};

// The two strategies of a pair contrast ("a vs b"); empty for "omnibus".
std::vector<std::string> contrast_strategies(const std::string& contrast);

}  // namespace tava::study

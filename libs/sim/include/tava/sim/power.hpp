// Power analysis by simulation: repeat a simulated study and count how often the repeated-measures ANOVA
// over the strategies (and each Bonferroni-adjusted pairwise test) is significant.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "tava/sim/study_runner.hpp"
#include "tava/stats/rm_anova.hpp"

namespace tava::sim {

// The simulable dependent measures of Table 1 (columns of missions.csv): study::simulated_measures().
const std::vector<std::string>& power_measures();

// One replication × measure: the ANOVA's p (Greenhouse-Geisser corrected when Mauchly's test rejects
// sphericity, stats::reported_test: the paper's rule, as in the report) and the Bonferroni pairwise p-values,
// pairs in strategy order.
struct ReplicationResult {
  int participants = 0;
  int replication = 0;  // 0-based
  std::string measure;
  double F = 0.0;  // +inf when the error variance is 0; 0 when undefined (no variation at all)
  double p = 1.0;  // the p used for the decision (1 when undefined)
  bool corrected = false;
  std::vector<double> pairwise_p;  // Bonferroni-adjusted
};

struct PowerOptions {
  std::vector<int> participants{12, 24, 36, 48};
  int replications = 100;
  int first_replication = 0, last_replication = -1;  // the slice to run (shards); -1: all
  std::uint64_t seed = 1;
  double alpha = 0.05;  // significance level of summarize_power (sphericity: stats::kSphericityAlpha)
  int threads = 1;
  std::function<void(long done, long total)> progress;
};

// The sweep (sweep.hpp) over the participant counts alone: replication r with n participants uses the study
// seed derive(seed, {n, r}); results in (n, r, measure)
// order, independent of the thread count.
std::vector<ReplicationResult> run_power(const StudyRunner& runner, const PowerOptions& options);

// Fraction of replications with p < alpha, per participant count × measure (and per pair).
struct PowerCell {
  int participants = 0;
  std::string measure;
  int replications = 0;
  double power = 0.0;
  std::vector<double> pairwise_power;
};
std::vector<PowerCell> summarize_power(const std::vector<ReplicationResult>& results, double alpha);

// "a vs b" for every pair of the study's strategies, in the order of ReplicationResult::pairwise_p.
std::vector<std::string> strategy_pairs(const study::Study& study);

// replications.csv: header "participants,replication,measure,F,p,gg_corrected,p_bonferroni_1,…" (one
// p_bonferroni column per strategy pair), one row per result; replication 1-based, numbers as in data.md's CSVs.
std::string replications_csv(const study::Study& study, const std::vector<ReplicationResult>& results);
// Parses replications.csv back (F "inf" is +infinity); `source` names it in messages. InvalidInput when the
// text is not such a file.
std::vector<ReplicationResult> parse_replications(std::string_view csv, const std::string& source);
// The replications of power shards (`tava power --shard I/N`) in the order of one unsharded run:
// (participant count in the order of `participants`, replication, measure).
std::vector<ReplicationResult> merge_replications(const std::vector<std::vector<ReplicationResult>>& shards,
                                                  const std::vector<int>& participants);
// power.csv: participants, measure, replications, power, then one column per strategy pair.
std::string power_csv(const study::Study& study, const std::vector<PowerCell>& cells);

// Analyses one simulated study's missions: one ANOVA per measure over the strategies.
stats::WideData wide_measure(const std::vector<ParticipantResult>& participants, const std::string& measure,
                             const std::vector<std::string>& strategies);

}  // namespace tava::sim

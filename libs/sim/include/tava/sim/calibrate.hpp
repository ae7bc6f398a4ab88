// Calibration of a simulated population against a target table (docs/population.md, "Calibration"):
// simulated method of moments with common random numbers. Every evaluation simulates the same participants
// (same seed) with other population/world parameters, summarises mean and SD per strategy of the simulated
// measures of Table 1, and scores them against the target table; a derivative-free optimiser (NLopt's
// Nelder–Mead in bound-normalised coordinates) minimises that distance. Deterministic for a seed and
// independent of the thread count (StudyRunner hands participants over in participant order).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tava/core/config.hpp"
#include "tava/core/trust.hpp"
#include "tava/study/study.hpp"

namespace tava::sim {

// One row of a target table (CSV header `measure,strategy,mean,sd,n`): a Table 1 cell.
struct TargetRow {
  std::string measure;   // a column of study::table1_measures()
  std::string strategy;  // a strategy name (to_string(Strategy))
  double mean = 0.0, sd = 0.0;
  int n = 0;
  bool simulated = true;  // false: a questionnaire measure, skipped by the fit
};
// InvalidInput (exit 2) naming `source`, the line and the column of the first bad cell.
std::vector<TargetRow> parse_targets(std::string_view csv, const std::string& source);

// Mean and SD (n − 1) per strategy × simulated measure of `participants` simulated participants.
struct Moment {
  std::string measure, strategy;
  double mean = 0.0, sd = 0.0;
  long n = 0;
};
// `trust_fit_cache` (optional) memoises the robots' trust fits across calls: the same moments, faster.
std::vector<Moment> simulate_moments(const study::Study& study, int participants, std::uint64_t seed, int threads,
                                     const std::shared_ptr<TrustFitCache>& trust_fit_cache = {});

// A target row next to its simulation. z_mean = (sim_mean − mean) / √(sd²/n + sim_sd²/n_sim); z_sd = (sim_sd − sd) /
// √(sd²/(2(n−1)) + sim_sd²/(2(n_sim−1))): the target's sampling error and the simulation's Monte-Carlo error.
struct FitRow {
  TargetRow target;
  double sim_mean = 0.0, sim_sd = 0.0;
  double z_mean = 0.0, z_sd = 0.0;
};
// The simulated target rows (in target order) with their z; a target without a simulated cell is InvalidInput.
std::vector<FitRow> compare(const std::vector<TargetRow>& targets, const std::vector<Moment>& moments);
// Σ (z_mean² + z_sd²) over the rows.
double distance(const std::vector<FitRow>& rows);

// The parameters `tava calibrate --fit` accepts, by path (e.g. population.kappa): the study file's keys whose
// descriptor has search bounds (study::Param::search); a distribution key by its mean (a beta keeps its
// concentration).
const std::vector<std::string>& calibration_parameters();
// The descriptor's default search bounds. InvalidInput naming the path and listing the choices for an unknown one.
Range default_bounds(const std::string& path);
// The accepted range of the study-file key (the limit of --bounds).
Range parameter_range(const std::string& path);
// InvalidInput when the key takes no part in `study` (study::unused_reason).
double get_parameter(const study::Study& study, const std::string& path);
void set_parameter(study::Study& study, const std::string& path, double value);

struct FitParameter {
  std::string name;  // the path
  double lo = 0.0, hi = 1.0;
};

struct CalibrateOptions {
  std::vector<FitParameter> parameters;
  int participants = 300;  // simulated per evaluation
  std::uint64_t seed = 1;  // the same in every evaluation (common random numbers)
  int threads = 1;
  int max_evaluations = 150;   // of the optimiser (the curvature for the standard errors comes on top)
  double tolerance = 1e-3;     // relative change of the normalised parameters at which the optimiser stops
  int early_participants = 0;  // > 0: the first 2/3 of the evaluations simulate only this many (coarse to fine)
  // > 1: that first stage (2/3 of max_evaluations each) from this many points, the study's values and then
  // seeded uniform draws inside the bounds (10 %–90 %); the rest of the evaluations go on from the best of them.
  int starts = 1;
  bool standard_errors = true;
  int bootstrap = 0;               // > 0: the SE from this many parametric-bootstrap refits instead of the curvature
  int bootstrap_evaluations = 40;  // per refit
  int profile_points = 0;          // > 0: D along each parameter's bounds at this many points (fit.html)
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT): stop and return the best so far
  std::function<void(int evaluation, double best)> progress;
};

// D along one parameter's bounds with the others at the optimum.
struct Profile {
  std::string parameter;
  std::vector<double> values, distances;
};

struct CalibrationResult {
  study::Study fitted;  // the base study with the best values set
  std::vector<FitParameter> parameters;
  std::vector<double> values;                  // best, per parameter
  std::vector<double> start;                   // where the optimiser started (the base study's values, clamped)
  std::vector<double> se;                      // standard error (NaN when the curvature does not identify it)
  std::string se_method;                       // "curvature" or "none"
  std::vector<std::vector<double>> bootstrap;  // the refits' values, per replicate
  std::vector<Profile> profiles;
  struct Start {
    std::vector<double> values;  // where the first stage started, per parameter
    double distance = 0.0;       // where it ended (on its participants)
  };
  std::vector<Start> starts;  // with CalibrateOptions::starts > 1
  std::vector<FitRow> rows;   // at the best values
  double distance = 0.0, start_distance = 0.0;
  int evaluations = 0;
  bool interrupted = false;
};

// Fits `options.parameters` of `base` to the simulated rows of `targets`. Standard errors from the curvature
// of the distance at the optimum: D ≈ −2 log L of the target moments, so Cov ≈ 2·H⁻¹ (central differences,
// step 5 % of each parameter's bounds; a parameter whose row of H is not positive definite gets NaN).
CalibrationResult calibrate(const study::Study& base, const std::vector<TargetRow>& targets,
                            const CalibrateOptions& options);

// Out-of-sample check: is a simulated mean inside the target's 95 % CI, mean ± t_{0.975, n−1}·sd/√n?
struct CiRow {
  TargetRow target;
  double lo = 0.0, hi = 0.0;
  double sim_mean = 0.0;
  bool inside = false;
};
std::vector<CiRow> ci_check(const std::vector<TargetRow>& targets, const std::vector<Moment>& moments);

// CSV texts of the output folder: fit.csv (measure, strategy, target_mean, target_sd, n, sim_mean, sim_sd,
// z_mean, z_sd), parameters.csv (name, value, lo, hi, se, start), validation.csv (measure, strategy,
// target_mean, ci_lo, ci_hi, sim_mean, inside; one block per population label).
std::string fit_csv(const std::vector<FitRow>& rows);
std::string parameters_csv(const CalibrationResult& result);
// profiles.csv: parameter, value, distance (CalibrationResult::profiles).
std::string profiles_csv(const CalibrationResult& result);
struct ValidationBlock {
  std::string population;  // e.g. "default", "fitted"
  std::vector<CiRow> rows;
  double distance = 0.0;  // D of the rows (the fit's distance, out of sample)
};
std::string validation_csv(const std::vector<ValidationBlock>& blocks);
// The offline page of a fit (self-contained HTML, no scripts): parameters, the fit table, the validation.
std::string fit_html(const CalibrationResult& result, const std::string& target_source,
                     const std::vector<ValidationBlock>& validation, const std::string& validation_source);

}  // namespace tava::sim

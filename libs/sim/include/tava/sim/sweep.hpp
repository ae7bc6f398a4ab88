// Parameter sweeps: a full factorial grid of study-file parameters × sample sizes, each cell a power analysis
// (run_power is the sweep without parameters). A cell's results depend only on the study, the sweep and the
// cell, so cells can run in any order, on any thread, in shares on other machines, and be resumed.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "tava/sim/power.hpp"
#include "tava/study/study.hpp"

namespace tava::sim {

// One varied study-file key (e.g. population.kappa) and its values, in the order given.
struct SweepAxis {
  std::string key;
  std::vector<double> values;
  bool operator==(const SweepAxis&) const = default;
};

// "KEY=V1,V2,…" or "KEY=LO:HI:N" (N evenly spaced values from LO to HI). The key must be a number, integer or
// distribution key of the study file (a distribution is set by its mean, as `tava calibrate --fit` does) that
// takes part in `base`; each value must lie in the key's accepted range. InvalidInput naming --vary, the key,
// the value and the range.
SweepAxis parse_axis(std::string_view text, const study::Study& base);
// The numeric keys --vary accepts, in study-file order.
std::vector<std::string> sweep_keys();

struct SweepSpec {
  std::vector<SweepAxis> axes;
  std::vector<int> participants{12, 24, 36, 48};
  int replications = 100;
  std::uint64_t seed = 1;
  double alpha = 0.05;
};

// A grid point × sample size. Cells are numbered (0-based) with the first axis slowest and the sample size
// fastest: the order of sweep.csv.
struct SweepCell {
  int index = 0;
  std::vector<double> values;  // one per axis
  int participants = 0;
};
std::vector<SweepCell> sweep_cells(const SweepSpec& spec);

// `base` with the cell's values set (and validated).
study::Study cell_study(const study::Study& base, const SweepSpec& spec, const SweepCell& cell);
// The root of the cell's streams: the sweep's seed, then Rng::derive(root, {axis k, bits of value k}).next()
// for each axis in turn. Replication r's study seed is Rng::derive(cell_seed, {participants, r}).next(), so a
// sweep without axes is `tava power` with the same seed.
std::uint64_t cell_seed(const SweepSpec& spec, const SweepCell& cell);

// Mean and SD (n − 1) of one measure under one strategy over every simulated participant of a cell's
// replications (n = participants × replications).
struct SweepMoment {
  std::string strategy, measure;
  long n = 0;
  double mean = 0.0, sd = 0.0;
};
struct CellResult {
  SweepCell cell;
  std::vector<ReplicationResult> replications;  // (replication, measure) order
  std::vector<SweepMoment> moments;             // (strategy in study order, measure) order
};

struct SweepRunOptions {
  int first_replication = 0, last_replication = -1;  // the slice of every cell (power shards); -1: all
  int threads = 1;
  const std::atomic<bool>* stop = nullptr;              // set: take no further work; unfinished cells are not reported
  std::function<void(long done, long total)> progress;  // replications done; from the calling thread
};
// Runs the replications of `cells` on `threads` threads and calls `finished` once per cell as soon as all its
// replications are done (serialised; cells may finish in any order). Each cell's result is independent of
// the thread count and of which other cells run.
void run_sweep(const study::Study& base, const SweepSpec& spec, const std::vector<SweepCell>& cells,
               const SweepRunOptions& options, const std::function<void(CellResult&&)>& finished);

// A cell's file (cells/cell-000001.json) and back; numbers round-trip exactly (an infinite F is null).
// InvalidInput naming `source` when the text is not such a file.
std::string cell_json(const CellResult& cell);
CellResult parse_cell(std::string_view text, const std::string& source);
// "cell-000001.json" for cell index 0.
std::string cell_file_name(int index);

// sweep.json: what determines every byte of the results (tool, study name, study file, axes, sizes,
// replications, seed, alpha); a resumed run and every share must carry the same one.
nlohmann::json sweep_json(const study::Study& base, const SweepSpec& spec);
// The spec back from sweep.json (the study is study.toml beside it). InvalidInput naming `source`.
SweepSpec parse_sweep_json(const nlohmann::json& doc, const std::string& source);

// sweep.csv: one row per cell × measure × strategy: cell, one column per axis key, participants,
// replications, measure, strategy, n, mean, sd, p_median (the median over replications of the measure's
// rm-ANOVA p), power (the share of replications with p < alpha). `cells` in cell order, all of them.
std::string sweep_csv(const SweepSpec& spec, const std::vector<CellResult>& cells);
// The offline page (no scripts): per measure a heatmap of power, grid points × sample sizes.
std::string sweep_html(const study::Study& base, const SweepSpec& spec, const std::vector<CellResult>& cells);

}  // namespace tava::sim

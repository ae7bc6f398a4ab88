// In-silico studies: simulated participants through a study's within-subject design (Latin square over
// strategy order, common random numbers across a participant's missions, layouts fixed per mission position).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tava/core/irl.hpp"
#include "tava/core/layout.hpp"
#include "tava/sim/participant.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/experiment.hpp"
#include "tava/study/study.hpp"

namespace tava::sim {

// Draws simulated participants from a study's population.
class PopulationSampler {
 public:
  explicit PopulationSampler(const study::Study& study);
  [[nodiscard]] Participant sample(Rng& rng) const;
  [[nodiscard]] const study::TrustPopulation& trust_population() const { return trust_; }

 private:
  study::Population spec_;
  study::TrustPopulation trust_;
};

struct ParticipantResult {
  int index = 0;                            // 0-based position in the study
  std::vector<study::MissionRow> missions;  // in mission order
  std::string missions_csv, trials_csv;     // the CSV lines, when formatting was requested
};

struct RunOptions {
  std::uint64_t seed = 1;
  int first = 0, last = 0;  // participants [first, last)
  int threads = 1;
  bool format_csv = true;
  std::function<void(long done, long total)> progress;  // called from the calling thread
  std::shared_ptr<TrustFitCache> trust_fit_cache;       // optional: shared with other runs (same results, faster)
};

class StudyRunner {
 public:
  explicit StudyRunner(study::Study study);

  [[nodiscard]] const study::Study& study() const { return experiment_.study(); }
  [[nodiscard]] const study::Experiment& experiment() const { return experiment_; }
  [[nodiscard]] const PopulationSampler& sampler() const { return sampler_; }
  [[nodiscard]] static std::string participant_id(int index);  // "sim-000001" for index 0

  // One participant's three (or k) missions; deterministic in (seed, index).
  [[nodiscard]] ParticipantResult run_participant(int index, std::uint64_t seed, bool format_csv,
                                                  const std::shared_ptr<TrustFitCache>& trust_fit_cache = {}) const;
  // All participants of `options`, on `threads` threads; `sink` receives them in participant order, so the
  // output does not depend on the thread count. Memory stays bounded (a block of participants at a time).
  void run(const RunOptions& options, const std::function<void(ParticipantResult&&)>& sink) const;

 private:
  study::Experiment experiment_;
  PopulationSampler sampler_;
};

}  // namespace tava::sim

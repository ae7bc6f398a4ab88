#include "tava/sim/study_runner.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>

#include "tava/core/error.hpp"
#include "tava/study/prior_file.hpp"

namespace tava::sim {

PopulationSampler::PopulationSampler(const study::Study& study)
    : spec_(study.population), trust_(study::load_trust_population(study.population, study.model.trust.bounds)) {}

Participant PopulationSampler::sample(Rng& rng) const {
  Participant p;
  p.theta = trust_.members[rng.below(trust_.members.size())];
  if (spec_.weights) {
    p.weights = spec_.weights->sample(rng);
  } else {
    const double w = std::clamp(spec_.health_weight.sample(rng), 0.0, 1.0);
    p.weights = {w, 1.0 - w};
  }
  p.kappa = std::max(0.0, spec_.kappa.sample(rng));
  p.behaviour = spec_.behaviour;
  p.slider_step = spec_.slider_step;
  p.preference_noise_sd = spec_.preference_noise_sd;
  p.model = spec_.model;
  p.trust_report = spec_.trust_report;
  if (p.model == study::ParticipantModel::own_judgement) {  // drawn last: the disuse population's draws stay the same
    p.follow_rate = std::clamp(spec_.follow_rate.sample(rng), 0.0, 1.0);
  }
  // The model family (docs/population.md §1.1): its draws come after everything else, always the same three
  // whenever one of its keys is set (so a fit's common random numbers hold across their values).
  const study::Population& s = spec_;
  const bool shifted = s.choice_weight_shift != 0.0 || s.choice_weight_sd != 0.0 || s.judge_weight_shift != 0.0 ||
                       s.judge_weight_sd != 0.0;
  if (shifted || s.scan_noise_sd != 0.0) {
    const double z_choice = rng.normal(), z_judge = rng.normal();
    p.perception_seed = rng.next();
    if (shifted) {
      if (p.weights.size() != 2) throw InvalidInput("population.choice_weight_*, judge_weight_*: need two objectives");
      const auto shift = [&](double mean, double sd, double z) {
        const double w = std::clamp(p.weights[0] + mean + sd * z, 0.0, 1.0);
        return Weights{w, 1.0 - w};
      };
      p.choice_weights = shift(s.choice_weight_shift, s.choice_weight_sd, z_choice);
      p.judge_weights = shift(s.judge_weight_shift, s.judge_weight_sd, z_judge);
    }
  }
  p.discount_slope = s.discount_slope;
  p.scan_noise_sd = s.scan_noise_sd;
  return p;
}

StudyRunner::StudyRunner(study::Study study) : experiment_(std::move(study)), sampler_(experiment_.study()) {}

std::string StudyRunner::participant_id(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "sim-%06d", index + 1);
  return buf;
}

ParticipantResult StudyRunner::run_participant(int index, std::uint64_t seed, bool format_csv,
                                               const std::shared_ptr<TrustFitCache>& trust_fit_cache) const {
  ParticipantResult result;
  result.index = index;
  Rng person_rng = Rng::derive(seed, {static_cast<std::uint64_t>(index), 1});
  const Participant person = sampler_.sample(person_rng);
  const study::Study& study = experiment_.study();
  const Scenario& scenario = *experiment_.scenario();
  const study::Schema schema(scenario);

  for (int position = 0; position < study.missions(); ++position) {
    const Strategy strategy = experiment_.strategy(index, position + 1);
    // Common random numbers: every mission of a participant replays the same stream of draws.
    Rng mission_rng = Rng::derive(seed, {static_cast<std::uint64_t>(index), 2});
    const MissionLayout& layout = experiment_.layout(position + 1);
    SessionConfig config = experiment_.session_config(strategy, position + 1, person.weights);
    config.trust_fit_cache = trust_fit_cache;
    const MissionRun run = run_mission(person, std::move(config), layout, mission_rng);

    study::MissionRow row;
    row.study = study.name;
    row.participant = participant_id(index);
    row.source = "simulated";
    row.mission = position + 1;
    row.strategy = std::string(to_string(strategy));
    row.prior = strategy == Strategy::aligned ? "true-weights" : experiment_.prior_name();
    row.layout_seed = layout.seed;
    row.preference = run.preference;
    row.initial_trust = run.initial_trust;
    study::fill_measures(row, scenario, run.records);
    row.true_weights = person.weights;
    row.true_alpha0 = person.theta.alpha0, row.true_beta0 = person.theta.beta0;
    row.true_v_s = person.theta.v_s, row.true_v_f = person.theta.v_f, row.true_kappa = person.kappa;
    if (format_csv) {
      study::append_csv(result.missions_csv, row, schema);
      for (const auto& record : run.records) {
        study::append_csv(result.trials_csv, study::trial_row(row, scenario, record), schema);
      }
    }
    result.missions.push_back(std::move(row));
  }
  return result;
}

void StudyRunner::run(const RunOptions& options, const std::function<void(ParticipantResult&&)>& sink) const {
  if (options.first < 0 || options.last < options.first) throw InvalidInput("participants: empty or negative range");
  const int threads = std::max(1, options.threads);
  const int block = 32 * threads;
  const long total = options.last - options.first;
  std::vector<ParticipantResult> results(block);
  for (int start = options.first; start < options.last; start += block) {
    const int count = std::min(block, options.last - start);
    std::atomic<int> next{0};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    const auto work = [&] {
      for (int i = next++; i < count; i = next++) {
        try {
          results[i] = run_participant(start + i, options.seed, options.format_csv, options.trust_fit_cache);
        } catch (...) {
          std::lock_guard lock(failure_mutex);
          if (!failure) failure = std::current_exception();
        }
      }
    };
    std::vector<std::jthread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    pool.clear();  // joins
    if (failure) std::rethrow_exception(failure);
    for (int i = 0; i < count; ++i) sink(std::move(results[i]));
    if (options.progress) options.progress(start + count - options.first, total);
  }
}

}  // namespace tava::sim

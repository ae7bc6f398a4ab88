// Simulated participants. The truth (true weights, trust parameters, rationality) lives only here; the
// robot's Session sees only what a real participant would show it: choices and trust reports.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tava/core/behaviour.hpp"
#include "tava/core/layout.hpp"
#include "tava/core/rng.hpp"
#include "tava/core/scenario.hpp"
#include "tava/core/session.hpp"
#include "tava/core/trust.hpp"
#include "tava/study/study.hpp"

namespace tava::sim {

struct Participant {
  TrustParams theta;   // true trust dynamics (model.md §3)
  Weights weights;     // true reward weights
  double kappa = 1.0;  // rationality when not following
  BehaviourModel behaviour = BehaviourModel::bounded_rationality_disuse;
  double slider_step = 0.02;         // reports are rounded to this step (0..100 in steps of 2)
  double preference_noise_sd = 0.0;  // SD of the stated preference around each true weight
  study::ParticipantModel model = study::ParticipantModel::disuse;
  double follow_rate = 1.0;  // ρ of own_judgement: follows with probability ρ·t
  study::TrustReport trust_report = study::TrustReport::model;
  // The model family of docs/population.md §1.1. Empty weights: the true (stated) weights.
  Weights choice_weights;             // the weights that choose (E R^h of the own judgement and of the conflict)
  Weights judge_weights;              // the weights that judge a recommendation's success (hence trust)
  double discount_slope = 0.0;        // λ of the conflict discount 2/(1 + exp(λ·Δ⁺))
  double scan_noise_sd = 0.0;         // perceived scan: logit(s') = logit(s) + N(0, sd)
  std::uint64_t perception_seed = 0;  // the stream of the perceived-scan noise (the same in every mission)

  [[nodiscard]] const Weights& choosing() const { return choice_weights.empty() ? weights : choice_weights; }
  [[nodiscard]] const Weights& judging() const { return judge_weights.empty() ? weights : judge_weights; }
};

// The conflict discount of docs/population.md §1.1: 2/(1 + exp(λ·Δ⁺)), Δ = max over b ≠ a^r of E R^h(b) −
// E R^h(a^r) (model units, the choosing weights); 1 when the participant's own judgement agrees or λ = 0.
double conflict_discount(std::span<const double> expected, int recommended, double slope);
// The scan as the participant reads it: logistic(logit(s) + sd·z), s clamped into [1e-9, 1 − 1e-9].
double perceived_scan(double after_scan, double sd, double z);

// t_i ~ Beta(α_i, β_i): the participant's trust after i interactions (model.md §3).
double draw_trust(const Participant& p, int successes, int failures, Rng& rng);
// The slider report of a trust: rounded to the slider step, in [0, 1].
double slider_report(const Participant& p, double trust);

// P(a^h = b | a^r = recommended, trust) of the participant's model at the after-scan level it perceives,
// `after_scan` (docs/population.md): with f = t·g(Δ) (disuse) or ρ·t·g(Δ) (own_judgement), g the conflict
// discount, disuse: f·[b = a^r] + (1 − f)·u_b (model.md §4 with its `behaviour` and κ); own_judgement:
// f·[b = a^r] + (1 − f)·softmax(κ·E R^h)_b; E R^h with the choosing weights.
void choice_probabilities(const Scenario& scenario, const Participant& p, int recommended, double trust,
                          double after_scan, std::span<double> out);
// The human's choice at a site given the recommendation, its current trust and the after-scan level.
int choose_action(const Scenario& scenario, const Participant& p, int recommended, double trust, double after_scan,
                  Rng& rng);

// The pre-mission preference a participant states: two objectives, the paper's slider over the first weight
// (true weight + N(0, sd), rounded to 0.01, in [0, 1]); more, 100 points allocated (each weight + N(0, sd), at
// least 0, normalised, rounded to whole points by the largest remainders).
Weights stated_preference(const Participant& participant, Rng& rng);

// The participant's successes: its own p_j, judged with its true weights on the realized outcome.
struct MissionRun {
  double initial_trust = 0.0;
  Weights preference;  // the pre-mission preference (stated_preference)
  std::vector<SiteRecord> records;
};

// Plays one mission: the participant draws its pre-mission trust, then per site sees the scan, the
// recommendation, chooses, sees the outcome and reports trust. `rng` holds the participant's own draws.
MissionRun run_mission(const Participant& participant, SessionConfig config, const MissionLayout& layout, Rng& rng);

}  // namespace tava::sim

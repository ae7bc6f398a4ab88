// Simulated participants. The truth (true weights, trust parameters, rationality) lives only here; the
// robot's Session sees only what a real participant would show it: choices and trust reports.
#pragma once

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
};

// t_i ~ Beta(α_i, β_i): the participant's trust after i interactions (model.md §3).
double draw_trust(const Participant& p, int successes, int failures, Rng& rng);
// The slider report of a trust: rounded to the slider step, in [0, 1].
double slider_report(const Participant& p, double trust);

// P(a^h = b | a^r = recommended, trust) of the participant's model at after-scan level `after_scan`
// (docs/population.md): disuse: model.md §4 with its `behaviour` and κ; own_judgement: ρ·t·[b = a^r] +
// (1 − ρ·t)·softmax(κ·E R^h)_b, with its own weights.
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

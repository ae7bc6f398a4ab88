#include "tava/sim/participant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tava/core/mdp.hpp"

namespace tava::sim {

double draw_trust(const Participant& p, int successes, int failures, Rng& rng) {
  const BetaShape shape = trust_distribution(p.theta, successes, failures);
  return rng.beta(shape.alpha, shape.beta);
}

double slider_report(const Participant& p, double trust) {
  return std::clamp(std::round(trust / p.slider_step) * p.slider_step, 0.0, 1.0);
}

double conflict_discount(std::span<const double> expected, int recommended, double slope) {
  if (slope == 0.0) return 1.0;
  double best_other = -std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b < expected.size(); ++b)
    if (static_cast<int>(b) != recommended) best_other = std::max(best_other, expected[b]);
  const double conflict = std::max(0.0, best_other - expected[static_cast<std::size_t>(recommended)]);
  return 2.0 / (1.0 + std::exp(slope * conflict));
}

double perceived_scan(double after_scan, double sd, double z) {
  if (sd == 0.0) return after_scan;
  const double s = std::clamp(after_scan, 1e-9, 1.0 - 1e-9);
  return 1.0 / (1.0 + std::exp(-(std::log(s / (1.0 - s)) + sd * z)));
}

void choice_probabilities(const Scenario& scenario, const Participant& p, int recommended, double trust,
                          double after_scan, std::span<double> out) {
  std::vector<double> expected(static_cast<std::size_t>(scenario.num_actions()));
  scenario.expected_rewards(p.choosing(), after_scan, expected);
  const double follow = trust * conflict_discount(expected, recommended, p.discount_slope);
  if (p.model == study::ParticipantModel::own_judgement) {
    action_probabilities(BehaviourModel::bounded_rationality_disuse, expected, p.kappa, recommended,
                         p.follow_rate * follow, out);
  } else {
    action_probabilities(p.behaviour, expected, p.kappa, recommended, follow, out);
  }
}

int choose_action(const Scenario& scenario, const Participant& p, int recommended, double trust, double after_scan,
                  Rng& rng) {
  const int n = scenario.num_actions();
  std::vector<double> probs(n);
  choice_probabilities(scenario, p, recommended, trust, after_scan, probs);
  double u = rng.uniform();
  for (int a = 0; a < n - 1; ++a) {
    if (u < probs[a]) return a;
    u -= probs[a];
  }
  return n - 1;
}

Weights stated_preference(const Participant& participant, Rng& rng) {
  const Weights& w = participant.weights;
  if (w.size() == 2) {  // the paper's slider over the first weight, in steps of 0.01
    const double slider = w[0] + participant.preference_noise_sd * rng.normal();
    const double first = std::clamp(std::round(slider * 100.0) / 100.0, 0.0, 1.0);
    return {first, 1.0 - first};
  }
  // 100 points allocated: each weight with its noise (at least 0), normalised, then rounded to whole points by the
  // largest remainders so that they sum to 100.
  std::vector<double> raw(w.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < w.size(); ++k)
    sum += raw[k] = std::max(0.0, w[k] + participant.preference_noise_sd * rng.normal());
  if (!(sum > 0.0)) raw.assign(w.size(), 1.0), sum = static_cast<double>(w.size());
  std::vector<int> points(w.size());
  std::vector<std::pair<double, std::size_t>> remainders;
  int given = 0;
  for (std::size_t k = 0; k < w.size(); ++k) {
    const double exact = 100.0 * raw[k] / sum;
    points[k] = static_cast<int>(std::floor(exact));
    given += points[k];
    remainders.emplace_back(exact - points[k], k);
  }
  std::stable_sort(remainders.begin(), remainders.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (int i = 0; given < 100; ++i, ++given) ++points[remainders[static_cast<std::size_t>(i)].second];
  Weights out;
  for (int p : points) out.push_back(p / 100.0);
  return out;
}

MissionRun run_mission(const Participant& participant, SessionConfig config, const MissionLayout& layout, Rng& rng) {
  MissionRun run;
  const Scenario& scenario = *config.scenario;
  run.preference = stated_preference(participant, rng);

  // The participant's own view of the robot's record: successes judged with its true weights.
  int successes = 0, failures = 0;
  const bool authors = participant.trust_report == study::TrustReport::authors;
  const auto mean_trust = [&] {
    const BetaShape shape = trust_distribution(participant.theta, successes, failures);
    return shape.alpha / (shape.alpha + shape.beta);
  };
  double trust = draw_trust(participant, 0, 0, rng);  // t_0 governs the choice at the first site
  run.initial_trust = slider_report(participant, trust);
  if (authors) trust = mean_trust();
  config.prior_threats = layout.prior_threat;
  Session session(std::move(config), run.initial_trust);
  run.records.reserve(layout.sites());
  // The perceived-scan noise has its own stream, so that the other draws do not depend on scan_noise_sd.
  Rng perception(participant.perception_seed);
  for (int i = 0; i < layout.sites(); ++i) {
    const Prompt& prompt = session.prompt(layout.after_scan[i]);
    const double seen = participant.scan_noise_sd == 0.0
                            ? layout.after_scan[i]
                            : perceived_scan(layout.after_scan[i], participant.scan_noise_sd, perception.normal());
    const int action = choose_action(scenario, participant, prompt.recommendation, trust, seen, rng);
    const bool good =
        recommendation_succeeded(scenario, participant.judging(), layout.threat[i], prompt.recommendation);
    (good ? successes : failures) += 1;
    trust = draw_trust(participant, successes, failures, rng);
    const double report = slider_report(participant, trust);
    if (authors) trust = mean_trust();
    run.records.push_back(session.submit({action, layout.threat[i], report}));
  }
  return run;
}

}  // namespace tava::sim

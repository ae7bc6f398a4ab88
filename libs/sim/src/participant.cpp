#include "tava/sim/participant.hpp"

#include <algorithm>
#include <cmath>

#include "tava/core/mdp.hpp"

namespace tava::sim {

double draw_trust(const Participant& p, int successes, int failures, Rng& rng) {
  const BetaShape shape = trust_distribution(p.theta, successes, failures);
  return rng.beta(shape.alpha, shape.beta);
}

double slider_report(const Participant& p, double trust) {
  return std::clamp(std::round(trust / p.slider_step) * p.slider_step, 0.0, 1.0);
}

void choice_probabilities(const Scenario& scenario, const Participant& p, int recommended, double trust,
                          double after_scan, std::span<double> out) {
  std::vector<double> expected(static_cast<std::size_t>(scenario.num_actions()));
  scenario.expected_rewards(p.weights, after_scan, expected);
  if (p.model == study::ParticipantModel::own_judgement) {
    action_probabilities(BehaviourModel::bounded_rationality_disuse, expected, p.kappa, recommended,
                         p.follow_rate * trust, out);
  } else {
    action_probabilities(p.behaviour, expected, p.kappa, recommended, trust, out);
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

MissionRun run_mission(const Participant& participant, SessionConfig config, const MissionLayout& layout, Rng& rng) {
  MissionRun run;
  const Scenario& scenario = *config.scenario;
  const int health = std::max(0, scenario.objective_index("health"));
  const double slider = participant.weights[health] + participant.preference_noise_sd * rng.normal();
  run.preference_health = std::clamp(std::round(slider * 100.0) / 100.0, 0.0, 1.0);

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
  for (int i = 0; i < layout.sites(); ++i) {
    const Prompt& prompt = session.prompt(layout.after_scan[i]);
    const int action = choose_action(scenario, participant, prompt.recommendation, trust, layout.after_scan[i], rng);
    const bool good = recommendation_succeeded(scenario, participant.weights, layout.threat[i], prompt.recommendation);
    (good ? successes : failures) += 1;
    trust = draw_trust(participant, successes, failures, rng);
    const double report = slider_report(participant, trust);
    if (authors) trust = mean_trust();
    run.records.push_back(session.submit({action, layout.threat[i], report}));
  }
  return run;
}

}  // namespace tava::sim

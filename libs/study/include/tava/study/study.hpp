// Study definitions: everything a simulated or real study needs, from presets or TOML study files
// (`tava simulate --print-study exp2` prints a preset as a file to start from). The only place that
// reads study files.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tava/core/config.hpp"
#include "tava/core/layout.hpp"
#include "tava/core/rng.hpp"
#include "tava/core/scenario.hpp"
#include "tava/core/strategy.hpp"
#include "tava/core/trust.hpp"
#include "tava/study/preregistration.hpp"
#include "tava/study/questionnaire.hpp"
#include "tava/study/task.hpp"

namespace tava::study {

// A distribution over a scalar of the simulated population.
struct Distribution {
  enum class Kind { constant, uniform, beta, gamma };
  Kind kind = Kind::constant;
  double a = 0.0;  // constant: value; uniform: low; beta: mean; gamma: mean
  double b = 0.0;  // uniform: high; beta: concentration (a + b of the Beta); gamma: sd
  static Distribution constant(double value) { return {Kind::constant, value, 0.0}; }
  static Distribution beta(double mean, double concentration) { return {Kind::beta, mean, concentration}; }
  [[nodiscard]] double sample(Rng& rng) const;
  [[nodiscard]] double mean() const;
  void validate(const std::string& what) const;
};

// How a simulated participant chooses (docs/population.md):
//   disuse:        follows the recommendation with probability t, else the `behaviour` model's not-following
//                  distribution (model.md §4; the default);
//   own_judgement: follows with probability ρ·t (ρ = follow_rate), else picks by its own judgement of the scan,
//                  softmax(κ·E R^h) with its own weights and κ.
enum class ParticipantModel { disuse, own_judgement };
// Which trust governs a choice and which is reported (docs/population.md):
//   model:   one draw t_i ~ Beta(α_i, β_i) per site is both the report after site i and the trust of the choice
//            at site i + 1 (model.md §3; the default);
//   authors: the authors' simulator: the choice uses the mean α_i / (α_i + β_i), the report is a separate draw.
enum class TrustReport { model, authors };

// The population's weights over m objectives: Dirichlet(concentration · mean), the m-objective form of the Beta of
// `health_weight` (which serves the paper's two objectives when this is not given).
struct WeightsDistribution {
  std::vector<double> mean;     // m entries > 0 summing to 1, in the task's objective order
  double concentration = 10.0;  // Σ of the Dirichlet's parameters
  [[nodiscard]] Weights sample(Rng& rng) const;
  bool operator==(const WeightsDistribution&) const = default;
};

struct Population {
  std::string trust_params = "bhat2022";  // "bhat2022" (embedded, 45 members) or a JSON file {Alpha, Beta, ws, wf}
  std::string out_of_bounds = "clamp";    // members outside the estimator bounds: "clamp" or "reject"
  Distribution health_weight = Distribution::beta(0.8, 10.0);  // true health weight, skewed towards health
  std::optional<WeightsDistribution> weights;        // true weights over m objectives; none: health_weight (m = 2)
  Distribution kappa = Distribution::constant(1.0);  // rationality when not following
  BehaviourModel behaviour = BehaviourModel::bounded_rationality_disuse;
  double preference_noise_sd = 0.05;  // preference slider = true weight + N(0, sd), rounded to 0.01
  double slider_step = 0.02;          // trust slider 0..100 in steps of 2
  ParticipantModel model = ParticipantModel::disuse;
  Distribution follow_rate = Distribution::constant(1.0);  // ρ of own_judgement, in [0, 1]; 1 for disuse
  TrustReport trust_report = TrustReport::model;
  // The participant model family (docs/population.md §1.1); every default keeps the weights one value and the
  // scan as shown, so a population without these keys draws and chooses exactly as before.
  double choice_weight_shift = 0.0;  // choosing health weight = stated + shift + N(0, sd), in [0, 1]
  double choice_weight_sd = 0.0;
  double judge_weight_shift = 0.0;  // judging health weight (success, hence trust) likewise
  double judge_weight_sd = 0.0;
  double discount_slope = 0.0;  // λ: follow probability × 2/(1 + exp(λ·Δ⁺)), Δ the conflict in model units
  double scan_noise_sd = 0.0;   // perceived scan: logit(s') = logit(s) + N(0, sd)
};

// A comprehension question of the instructions: the participant must pick `answer` among `options`.
struct ComprehensionQuestion {
  std::string id, question;
  std::vector<std::string> options;
  std::string answer;  // one of options
};

// What the browser testbed and the experiment server need beyond the model (table [testbed] of a study file;
// testbed.md). Ignored by the simulator.
// Who may take part in the browser: any device, or desktop browsers only (phones and tablets get a "please use a
// computer" page before enrolment; the rule is the page's, web/README.md).
enum class Devices { any, desktop };
std::string_view to_string(Devices devices);

struct Testbed {
  std::string completion_url;  // recruitment platform redirect after the last save; "" = none (http[s]://…)
  std::string consent_text, instructions_text, debrief_text;
  std::vector<ComprehensionQuestion> comprehension;  // all must be answered correctly to continue
  // Wrong comprehension answers at this many attempts screen the participant out (step declined, their place
  // freed, the screened-out code shown); 0: they may try again as often as they like.
  int comprehension_attempts = 0;
  bool pilot = false;  // every participant of this study is a pilot (data kept apart from real data)
  // The real waits of a site on the page (s): the armored robot's deployment (the paper: "about 15 seconds"),
  // shown as the robot's progress, then the search. The world's time costs are [world] search/deploy_time_s.
  double deploy_wait_s = 15.0;
  double search_wait_s = 1.0;
  // Operational limits of the experiment server (not part of the stored study definition: changing them
  // changes no participant's agent, so a running study may change them without a new name):
  int max_participants = 1000;  // enrolments beyond it are refused (503 study_full); non-pilot participants
                                // that neither declined nor were excluded nor timed out count (the Latin-square
                                // slots)
  double timeout_min = 90.0;    // a participant silent for longer (min; no accepted request of theirs) is
                                // timed out: their row and place are freed, their requests 410 timed_out
  int fast_answer_ms = 500;     // flag_fast: the median gap between a participant's stored answers in a
                                // mission is below this many ms (a scripted run); 0: never flagged
  double flag_hidden_s = 60.0;  // flag_hidden: the page was hidden (another tab, another window) for longer than
                                // this many seconds in all (docs/data.md); 0: never flagged
  Devices devices = Devices::any;
  // Who runs the study (consent and last page) and the recruitment platform's completion code (the last page;
  // `{completion_code}` in completion_url is replaced by it). Empty: none.
  std::string contact, institution, ethics_approval, completion_code;
  // The code of the participants screened out (declined consent, or comprehension_attempts used up): shown on
  // their last page and put into completion_url likewise (Prolific: a second completion code). Empty: none.
  std::string screened_out_code;
  // completion_url with {completion_code} replaced by `code` ("" without a completion_url).
  [[nodiscard]] std::string completion_link(const std::string& code) const;
  [[nodiscard]] std::string completion_link() const { return completion_link(completion_code); }
  Testbed();              // the default texts and questions
  void validate() const;  // the questions (scalar keys: Study::validate); throws InvalidInput naming the key
};

struct Study {
  std::string name = "exp2-uninformed";
  std::string description;
  int sites = 40;
  SearchThreatCosts costs;  // the paper's task: model costs H, C and the world's consequences
  // The task of the study file's [[objective]] and [[action]] tables; none: the paper's (costs, [testbed] waits).
  std::optional<Task> task_tables;
  ModelConfig model;                       // the robot's model (model.md)
  std::string trust_prior = "population";  // for trust_estimation = "map": "population" (fitted to the population)
  LayoutOptions layout;                    // layout.sites is kept equal to `sites`
  std::vector<std::uint64_t> layout_seeds{101, 102, 103};  // one per mission position
  std::string prior = "uniform";  // the robot's prior b_0: "uniform", "informed" or a prior file
  std::vector<Strategy> strategies{Strategy::non_learner, Strategy::non_adaptive_learner, Strategy::adaptive_learner};
  std::vector<std::vector<int>> latin_square{{0, 1, 2}, {1, 2, 0}, {2, 0, 1}};  // rows: orders of strategy indices
  Population population;
  Testbed testbed;
  // The questionnaires, in the order they are shown within a placement ([[questionnaire]] tables; a study
  // file's table replaces the base's of the same id, adds a new one, or with `remove = true` drops it).
  std::vector<Questionnaire> questionnaires = paper_battery();
  Preregistration preregistration;  // [preregistration] (preregistration.hpp); empty: none

  // The task the participants do: task_tables, or the paper's.
  [[nodiscard]] Task task() const;
  [[nodiscard]] Scenario scenario() const { return task_tables ? task_tables->scenario() : search_and_threat(costs); }
  [[nodiscard]] int missions() const { return static_cast<int>(strategies.size()); }
  [[nodiscard]] const Questionnaire* questionnaire(std::string_view id) const;
  // The questionnaires of one placement, in study order.
  [[nodiscard]] std::vector<const Questionnaire*> questionnaires_at(Placement placement) const;
  void validate() const;  // throws InvalidInput naming the key
};

// "exp1" (informed prior; robot weight = its mean) or "exp2" (uniform prior; robot weight 0.5). The same
// population in both: the experiments differ in the robot's prior, not in the people.
Study preset(const std::string& name);
// A preset name, or the path of a TOML study file (keys as printed by to_toml; unknown keys are errors).
Study load_study(const std::string& spec);
Study parse_study(const std::string& toml_text, const std::string& source);
// The study as a study file (every key). `operational = false` leaves out the keys that do not change a
// participant's agent ([testbed] max_participants, fast_answer_ms, flag_hidden_s, devices): the definition the server
// stores and compares at start (so a running study may raise its cap; the text of databases made before those keys
// existed stays the same).
std::string to_toml(const Study& study, bool operational = true);

// The population's trust parameters, after the out-of-bounds rule; `clamped`/`rejected` count members.
struct TrustPopulation {
  std::vector<TrustParams> members;
  int clamped = 0;
  int rejected = 0;
  std::string source;
};
TrustPopulation load_trust_population(const Population& population, const TrustBounds& bounds);

}  // namespace tava::study

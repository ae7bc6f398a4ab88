#include "tava/study/study.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "embedded_data.hpp"
#include "questionnaire_toml.hpp"
#include "task_toml.hpp"
#include "tava/core/error.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/measures.hpp"
#include "tava/study/params.hpp"
#include "tava/study/prior_file.hpp"
#include "toml_io.hpp"

namespace tava::study {

using toml_io::names_text;
using toml_io::number;
using toml_io::quoted;
using toml_io::TableReader;

// ---- distributions -----------------------------------------------------------------------------------

double Distribution::sample(Rng& rng) const {
  switch (kind) {
    case Kind::constant:
      return a;
    case Kind::uniform:
      return a + (b - a) * rng.uniform();
    case Kind::beta:
      return rng.beta(a * b, (1.0 - a) * b);
    case Kind::gamma: {
      const double shape = (a / b) * (a / b);
      return rng.gamma(shape) * (a / shape);
    }
  }
  return a;
}

double Distribution::mean() const {
  return kind == Kind::uniform ? 0.5 * (a + b) : a;
}

Weights WeightsDistribution::sample(Rng& rng) const {
  if (mean.size() == 2) {  // the Beta of the first weight
    const double w = rng.beta(mean[0] * concentration, mean[1] * concentration);
    return {w, 1.0 - w};
  }
  Weights w(mean.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < mean.size(); ++k) sum += w[k] = rng.gamma(mean[k] * concentration);
  for (double& x : w) x /= sum;
  return w;
}

// Each kind's name and its two parameters (a, b): TOML sub-key, accepted range, default. The one source for
// reading, writing (to_toml) and validate(); constant has one parameter.
namespace {
struct KindParam {
  const char* key;
  Range range;
  double fallback;
};
struct DistributionKind {
  Distribution::Kind kind;
  const char* name;
  KindParam a, b;
};
constexpr std::array<DistributionKind, 4> kDistributionKinds{{
    {Distribution::Kind::constant, "constant", {"value", {-1e9, 1e9}, 0.0}, {nullptr, {0.0, 0.0}, 0.0}},
    {Distribution::Kind::uniform, "uniform", {"low", {-1e9, 1e9}, 0.0}, {"high", {-1e9, 1e9}, 1.0}},
    {Distribution::Kind::beta, "beta", {"mean", {1e-6, 1.0 - 1e-6}, 0.5}, {"concentration", {1e-3, 1e6}, 2.0}},
    {Distribution::Kind::gamma, "gamma", {"mean", {1e-9, 1e9}, 1.0}, {"sd", {1e-9, 1e9}, 1.0}},
}};

const DistributionKind& distribution_kind(Distribution::Kind kind) {
  for (const auto& k : kDistributionKinds)
    if (k.kind == kind) return k;
  throw std::logic_error("distribution kind without a descriptor");
}
}  // namespace

void Distribution::validate(const std::string& what) const {
  const DistributionKind& k = distribution_kind(kind);
  require_in_range(what + "." + k.a.key, a, k.a.range);
  if (k.b.key != nullptr) require_in_range(what + "." + k.b.key, b, k.b.range);
  if (kind == Kind::uniform) require_in_range(what + ".high", b, a, k.b.range.hi);
}

namespace {
std::string distribution_toml(const Distribution& d);
}  // namespace

// ---- validation ---------------------------------------------------------------------------------------

// The scalar keys (ranges, names, texts) are checked by their descriptors (params.hpp); what follows are
// the rules about lists and about several keys together.
namespace {

// The questionnaires one by one, then their data columns: the scores of pre- and post-mission questionnaires
// are missions.csv columns (muir_trust, reliance_intentions and workload are filled by the scores that name
// them; no other fixed column may be named), the items and scores of pre-experiment and end questionnaires
// participants.csv columns; no column twice.
void validate_questionnaires(const std::vector<Questionnaire>& list, const Schema& schema) {
  static const std::set<std::string> fillable{"muir_trust", "reliance_intentions", "workload"};
  std::set<std::string> ids, mission_columns, participant_columns;
  std::set<std::string> fixed_mission, fixed_participant;
  for (const auto& name : mission_column_names(schema)) fixed_mission.insert(name);
  for (const auto& c : columns(ParticipantRow{})) fixed_participant.insert(std::string(c.name));
  for (std::size_t i = 0; i < list.size(); ++i) {
    const Questionnaire& q = list[i];
    const std::string where = "questionnaire." + (q.id.empty() ? "[" + std::to_string(i + 1) + "]" : q.id);
    q.validate(where);
    if (!ids.insert(q.id).second) throw InvalidInput(where + ": the id '" + q.id + "' appears twice");
    const bool per_mission = q.placement == Placement::pre_mission || q.placement == Placement::post_mission;
    const auto add = [&](const std::string& column, const std::string& key) {
      if (per_mission) {
        if (fixed_mission.count(column) && !fillable.count(column)) {
          throw InvalidInput(where + "." + key + ": the column '" + column + "' is a fixed column of missions.csv");
        }
        if (!mission_columns.insert(column).second) {
          throw InvalidInput(where + "." + key + ": the missions.csv column '" + column + "' is filled twice");
        }
      } else {
        if (fixed_participant.count(column)) {
          throw InvalidInput(where + "." + key + ": the column '" + column + "' is a fixed column of participants.csv");
        }
        if (!participant_columns.insert(column).second) {
          throw InvalidInput(where + "." + key + ": the participants.csv column '" + column + "' appears twice");
        }
      }
    };
    if (!per_mission) {
      for (const auto& it : q.items) add(q.id + "_" + it.id, "item." + it.id);
    }
    for (const auto& sc : q.scores) add(q.column(sc), "score." + sc.id);
  }
}

}  // namespace

const Questionnaire* Study::questionnaire(std::string_view id) const {
  const auto it = std::find_if(questionnaires.begin(), questionnaires.end(), [&](const auto& q) { return q.id == id; });
  return it == questionnaires.end() ? nullptr : &*it;
}

std::vector<const Questionnaire*> Study::questionnaires_at(Placement placement) const {
  std::vector<const Questionnaire*> out;
  for (const auto& q : questionnaires) {
    if (q.placement == placement) out.push_back(&q);
  }
  return out;
}

void Study::validate() const {
  for (const Param& param : study_params()) validate_param(param, *this);
  if (strategies.empty()) throw InvalidInput("strategies: needs at least one strategy");
  if (layout_seeds.size() != strategies.size()) {
    throw InvalidInput("layout.seeds: has " + std::to_string(layout_seeds.size()) + " seeds, needs one per mission (" +
                       std::to_string(strategies.size()) + ")");
  }
  const auto k = static_cast<int>(strategies.size());
  if (latin_square.empty()) throw InvalidInput("design.latin_square: needs at least one row");
  for (std::size_t r = 0; r < latin_square.size(); ++r) {
    std::vector<int> sorted = latin_square[r];
    std::sort(sorted.begin(), sorted.end());
    std::vector<int> expected(k);
    for (int i = 0; i < k; ++i) expected[i] = i;
    if (sorted != expected) {
      throw InvalidInput("design.latin_square: row " + std::to_string(r + 1) +
                         " must be an order of the strategy indices 0.." + std::to_string(k - 1));
    }
  }
  testbed.validate();
  if (task_tables) task_tables->validate();
  const int m = task_tables ? task_tables->num_objectives() : 2;
  {
    // The IRL belief holds one number per grid point and updates all of them at every site.
    constexpr double kMaxGridPoints = 20000;
    const long divisions = std::lround(1.0 / model.grid_step);
    const auto points = [&](long div) {
      double count = 1.0;  // C(div + m − 1, m − 1)
      for (int j = 1; j < m; ++j) count = count * static_cast<double>(div + j) / j;
      return count;
    };
    if (points(divisions) > kMaxGridPoints) {
      std::string coarser = "0.5";
      for (const long div : {100L, 50L, 40L, 20L, 10L, 8L, 5L, 4L}) {
        if (points(div) <= kMaxGridPoints) {
          coarser = format_value(1.0 / static_cast<double>(div));
          break;
        }
      }
      throw InvalidInput("model.grid_step: " + format_value(model.grid_step) + " gives " +
                         format_value(std::round(points(divisions))) + " weight points for " + std::to_string(m) +
                         " objectives (at most 20000); use a coarser step, e.g. " + coarser);
    }
  }
  if (const auto& w = population.weights) {
    if (static_cast<int>(w->mean.size()) != m) {
      throw InvalidInput("population.weights.mean: has " + std::to_string(w->mean.size()) +
                         " entries, needs one per objective (" + std::to_string(m) + ")");
    }
    double sum = 0.0;
    for (double x : w->mean) {
      require_in_range("population.weights.mean", x, 1e-6, 1.0);
      sum += x;
    }
    if (std::abs(sum - 1.0) > 1e-9) {
      throw InvalidInput("population.weights.mean: sums to " + format_value(sum) + ", must sum to 1");
    }
    require_in_range("population.weights.concentration", w->concentration, 1e-3, 1e6);
  } else if (task_tables) {
    throw InvalidInput(
        "population.weights: a study with [[objective]] tables needs the population's weights, e.g. "
        "weights = { distribution = \"dirichlet\", mean = [...], concentration = 10 } (one mean per "
        "objective)");
  }
  const Schema schema(scenario());
  for (const auto& names : {mission_column_names(schema), trial_column_names(schema)}) {
    std::set<std::string> seen;
    for (const auto& column : names) {
      if (!seen.insert(column).second) {
        throw InvalidInput("objective: an objective's column '" + column +
                           "' is also another column of the data files; give the objective another id");
      }
    }
  }
  validate_questionnaires(questionnaires, schema);
  const auto& rho = population.follow_rate;
  if (population.model == ParticipantModel::disuse && !(rho.kind == Distribution::Kind::constant && rho.a == 1.0)) {
    throw InvalidInput(
        "population.follow_rate: " + distribution_toml(rho) +
        " needs population.model = \"own-judgement\" (the disuse participant follows with probability t)");
  }
  if (population.model == ParticipantModel::own_judgement &&
      population.behaviour != BehaviourModel::bounded_rationality_disuse) {
    throw InvalidInput(
        "population.behaviour: '" + std::string(to_string(population.behaviour)) +
        "' does not apply to population.model = \"own-judgement\" (its own judgement is softmax(kappa * E R), brd)");
  }
  if (m != 2) {
    for (const auto& [key, value] : {std::pair{"choice_weight_shift", population.choice_weight_shift},
                                     {"choice_weight_sd", population.choice_weight_sd},
                                     {"judge_weight_shift", population.judge_weight_shift},
                                     {"judge_weight_sd", population.judge_weight_sd}}) {
      if (value != 0.0) {
        throw InvalidInput(std::string("population.") + key + ": " + format_value(value) +
                           " shifts a health weight, which only a task of two objectives has (this one has " +
                           std::to_string(m) + "); leave it 0");
      }
    }
  }
}

Task Study::task() const {
  return task_tables ? *task_tables : paper_task(costs, testbed.search_wait_s, testbed.deploy_wait_s);
}

// ---- testbed ------------------------------------------------------------------------------------------

std::string_view to_string(Devices devices) {
  return devices == Devices::desktop ? "desktop" : "any";
}

std::string Testbed::completion_link() const {
  std::string out = completion_url;
  const std::string mark = "{completion_code}";
  for (auto at = out.find(mark); at != std::string::npos; at = out.find(mark, at + completion_code.size()))
    out.replace(at, mark.size(), completion_code);
  return out;
}

Testbed::Testbed()
    : consent_text(
          "You are invited to take part in a study on how people work with a recommender agent. You will play three "
          "short search missions in your browser (about 30 minutes). Taking part is voluntary; you may stop at any "
          "time. We store your answers and choices under a random id, without your name."),
      instructions_text(
          "You search the sites of a town for threats. Before each site a drone scans it and reports the chance of a "
          "threat. An agent recommends whether to use the armored robot: it protects you from a threat (no health "
          "lost) but makes the search slower. Going in alone is faster, but you lose health if a threat is there. "
          "After every site, tell us how much you trust the agent's recommendations with the trust slider."),
      debrief_text(
          "Thank you! The study compares agents that learn what you care about (health or time) with agents that "
          "do not. Your data are stored; you may now close this page."),
      comprehension{{"scan",
                     "What does the drone's scan tell you?",
                     {"The chance that a threat is at the site", "Where the next site is", "How much health you have"},
                     "The chance that a threat is at the site"},
                    {"armored",
                     "What does the armored robot do?",
                     {"It protects you from a threat but takes extra time", "It makes the search faster",
                      "It removes every threat of the town"},
                     "It protects you from a threat but takes extra time"},
                    {"slider",
                     "When do you report your trust in the agent?",
                     {"After every site", "Only at the end of the mission", "Never"},
                     "After every site"}} {}

void Testbed::validate() const {
  std::set<std::string> ids;
  for (const auto& q : comprehension) {
    if (q.id.empty()) throw InvalidInput("testbed.comprehension: every question needs an id");
    if (!ids.insert(q.id).second) throw InvalidInput("testbed.comprehension: id '" + q.id + "' appears twice");
    if (q.options.size() < 2)
      throw InvalidInput("testbed.comprehension." + q.id + ".options: needs at least 2 options");
    if (std::find(q.options.begin(), q.options.end(), q.answer) == q.options.end()) {
      throw InvalidInput("testbed.comprehension." + q.id + ".answer: '" + q.answer + "' is not one of its options");
    }
  }
}

// ---- presets ------------------------------------------------------------------------------------------

Study preset(const std::string& name) {
  Study s;
  if (name == "exp1") {
    s.name = "exp1-informed";
    s.description = "Experiment 1 of Bhat et al. (HRI 2024): the robot starts from the informed prior";
    s.prior = "informed";
  } else if (name == "exp2") {
    s.name = "exp2-uninformed";
    s.description = "Experiment 2 of Bhat et al. (HRI 2024): the robot starts from the uniform prior";
    s.prior = "uniform";
  } else {
    throw InvalidInput("study: '" + name + "' is not a preset (exp1, exp2) or a .toml file");
  }
  return s;
}

// ---- the parameters -----------------------------------------------------------------------------------

namespace {

template <auto... Path>
constexpr NumberParam num(Range range) {
  return {&Member<Path...>::get, &Member<Path...>::get, range};
}
template <auto... Path>
constexpr IntegerParam integer(long lo, long hi) {
  return {&Member<Path...>::get, &Member<Path...>::get, lo, hi};
}
template <auto... Path>
constexpr TextParam text(std::string (*problem)(const std::string&) = nullptr) {
  return {&Member<Path...>::get, &Member<Path...>::get, problem};
}
template <auto... Path>
constexpr FlagParam flag() {
  return {&Member<Path...>::get, &Member<Path...>::get};
}
template <auto... Path>
constexpr DistributionParam distribution(std::span<const Distribution::Kind> kinds, Range values,
                                         std::string_view what) {
  return {&Member<Path...>::get, &Member<Path...>::get, kinds, values, what};
}
constexpr Distribution::Kind kUnitKinds[] = {Distribution::Kind::constant, Distribution::Kind::uniform,
                                             Distribution::Kind::beta};
constexpr Distribution::Kind kPositiveKinds[] = {Distribution::Kind::constant, Distribution::Kind::uniform,
                                                 Distribution::Kind::gamma};

constexpr std::string_view kBehaviours[] = {"brd", "reverse-psychology", "disuse"};
constexpr std::string_view kIrlTrusts[] = {"last-report", "estimate"};
constexpr std::string_view kEstimations[] = {"mle", "map"};
constexpr std::string_view kDevices[] = {"any", "desktop"};
constexpr std::string_view kParticipantModels[] = {"disuse", "own-judgement"};
constexpr std::string_view kTrustReports[] = {"model", "authors"};

template <auto... Path>
constexpr ChoiceParam behaviour() {
  return {[](const Study& s) { return std::string(to_string(Member<Path...>::get(s))); },
          [](Study& s, const std::string& name) {
            const auto b = behaviour_model_from_string(name);
            if (b) Member<Path...>::get(s) = *b;
            return b.has_value();
          },
          kBehaviours};
}

std::string not_empty(const std::string& v) {
  return v.empty() ? "must not be empty" : "";
}
std::string prior_problem(const std::string& v) {
  return v.empty() ? "must be uniform, informed or a prior file" : "";
}
std::string trust_prior_problem(const std::string& v) {
  return v == "population" ? "" : "'" + v + "' is not 'population'";
}
std::string out_of_bounds_problem(const std::string& v) {
  return v == "clamp" || v == "reject" ? "" : "'" + v + "' is not 'clamp' or 'reject'";
}
std::string url_problem(const std::string& v) {
  return v.empty() || v.rfind("https://", 0) == 0 || v.rfind("http://", 0) == 0
             ? ""
             : "'" + v + "' must start with https:// or http:// (or be empty)";
}

// A completion code of a recruitment platform (Prolific's, e.g. C1A2B3C4): letters, digits, - and _.
std::string completion_code_problem(const std::string& v) {
  if (v.size() > 64) return "'" + v.substr(0, 64) + "…' has more than 64 characters";
  for (const unsigned char c : v) {
    if (std::isalnum(c) == 0 && c != '-' && c != '_')
      return "'" + v + "' may hold only letters, digits, - and _ (or be empty)";
  }
  return "";
}

using S = Study;
using M = ModelConfig;
using T = TrustFitOptions;
using B = TrustBounds;
using C = SearchThreatCosts;
using L = LayoutOptions;
using P = Population;
using TB = Testbed;

const std::vector<Param>& param_table() {
  static const std::vector<Param> table = {
      {"", "name", text<&S::name>(not_empty)},
      {"", "description", text<&S::description>()},
      {"", "sites", integer<&S::sites>(1, layout_range::kMaxSites), 18, "N, sites per mission"},

      {"model", "kappa", num<&S::model, &M::kappa>(model_range::kappa), 17,
       "rationality in the robot's behaviour model"},
      {"model", "gamma", num<&S::model, &M::gamma>(model_range::gamma), 17, "MDP discount"},
      {"model", "grid_step", num<&S::model, &M::grid_step>(model_range::grid_step), 12,
       "IRL grid over the health weight"},
      {"model", "health_cost", num<&S::costs, &C::health_cost>(cost_range::model_cost), 9, "H, model units"},
      {"model", "time_cost", num<&S::costs, &C::time_cost>(cost_range::model_cost), 11, "C, model units"},
      {"model", "behaviour", behaviour<&S::model, &M::behaviour>(), 11, "brd | reverse-psychology | disuse"},
      {"model", "irl_trust",
       ChoiceParam{[](const Study& s) { return std::string(to_string(s.model.irl_trust)); },
                   [](Study& s, const std::string& name) {
                     if (name != kIrlTrusts[0] && name != kIrlTrusts[1]) return false;
                     s.model.irl_trust = name == kIrlTrusts[0] ? IrlTrust::last_report : IrlTrust::estimate;
                     return true;
                   },
                   kIrlTrusts},
       3, "last-report | estimate"},
      {"model", "trust_estimation",
       ChoiceParam{[](const Study& s) { return std::string(to_string(s.model.trust.estimation)); },
                   [](Study& s, const std::string& name) {
                     if (name != kEstimations[0] && name != kEstimations[1]) return false;
                     s.model.trust.estimation = name == kEstimations[0] ? TrustEstimation::maximum_likelihood
                                                                        : TrustEstimation::maximum_a_posteriori;
                     return true;
                   },
                   kEstimations},
       4, "mle | map"},
      {"model", "trust_prior", text<&S::trust_prior>(trust_prior_problem), 1,
       "prior over theta for map: fitted to the population"},
      {"model", "shape_lower", num<&S::model, &M::trust, &T::bounds, &B::shape_lo>(model_range::bound), 10,
       "bounds of alpha0, beta0"},
      {"model", "shape_upper", num<&S::model, &M::trust, &T::bounds, &B::shape_hi>(model_range::bound)},
      {"model", "rate_lower", num<&S::model, &M::trust, &T::bounds, &B::rate_lo>(model_range::bound), 11,
       "bounds of v_s, v_f"},
      {"model", "rate_upper", num<&S::model, &M::trust, &T::bounds, &B::rate_hi>(model_range::bound)},
      {"model", "report_floor", num<&S::model, &M::trust, &T::report_floor>(model_range::report_floor), 8,
       "reports are clipped to [floor, ceiling]"},
      {"model", "report_ceiling", num<&S::model, &M::trust, &T::report_ceiling>(model_range::report_ceiling)},
      {"model", "initial_v_s", num<&S::model, &M::trust, &T::initial_v_s>(model_range::initial_rate)},
      {"model", "initial_v_f", num<&S::model, &M::trust, &T::initial_v_f>(model_range::initial_rate)},
      {"model", "gradient_tolerance",
       num<&S::model, &M::trust, &T::gradient_tolerance>(model_range::gradient_tolerance)},
      {"model", "max_evaluations",
       integer<&S::model, &M::trust, &T::max_evaluations>(static_cast<long>(model_range::max_evaluations.lo),
                                                          static_cast<long>(model_range::max_evaluations.hi)),
       3, "cap on objective evaluations per trust fit", Stored::unless_default},

      {"world", "health_loss", num<&S::costs, &C::health_loss>({0.0, 1e6}), 10, "points lost to an unprotected threat",
       Stored::always, Range{1.0, 15.0}},
      {"world", "start_health", num<&S::costs, &C::start_health>({1e-9, 1e9})},
      {"world", "search_time_s", num<&S::costs, &C::search_time_s>({0.0, 1e6}), 0, "", Stored::always,
       Range{5.0, 60.0}},
      {"world", "deploy_time_s", num<&S::costs, &C::deploy_time_s>({0.0, 1e6}), 8, "extra time of the armored robot",
       Stored::always, Range{0.0, 60.0}},
      {"world", "time_budget_s", num<&S::costs, &C::time_budget_s>({1e-9, 1e9}), 6, "for the performance score"},

      {"layout", "threat_fraction", num<&S::layout, &L::threat_fraction>(layout_range::threat_fraction), 4,
       "exactly round(fraction * N) threats", Stored::always, Range{0.3, 0.8}},
      {"layout", "prior_threat", num<&S::layout, &L::prior_threat>(layout_range::prior_threat), 7,
       "the robot's prior threat level at every site"},
      {"layout", "scan_a", num<&S::layout, &L::scan_a>(layout_range::scan), 16,
       "after-scan ~ Beta(a, b), mirrored at threats", Stored::always, Range{1.0, 30.0}},
      {"layout", "scan_b", num<&S::layout, &L::scan_b>(layout_range::scan), 0, "", Stored::always, Range{1.0, 60.0}},
      {"layout", "seeds", Structured::layout_seeds, 7,
       "one layout per mission position, the same for every participant"},

      {"robot", "prior", text<&S::prior>(prior_problem), 10, "uniform | informed | a prior file (JSON)"},
      {"robot", "strategies", Structured::strategies},

      {"design", "latin_square", Structured::latin_square, 3,
       "rows: strategy orders; participant i gets row i mod rows"},

      {"population", "trust_params", text<&S::population, &P::trust_params>(not_empty), 3,
       "bhat2022 (45 fitted participants) or a JSON file"},
      {"population", "out_of_bounds", text<&S::population, &P::out_of_bounds>(out_of_bounds_problem), 5,
       "clamp | reject members outside the bounds"},
      {"population", "health_weight",
       distribution<&S::population, &P::health_weight>(kUnitKinds, {0.0, 1.0}, "a weight in [0, 1]"), 0, "",
       Stored::always, Range{0.3, 0.95}},
      {"population", "weights", Structured::population_weights, 9,
       "m objectives: Dirichlet(concentration * mean) (m = 2: its Beta)", Stored::unless_default},
      {"population", "kappa", distribution<&S::population, &P::kappa>(kPositiveKinds, {0.0, 1e9}, "a rationality ≥ 0"),
       0, "", Stored::always, Range{0.0, 3.0}},
      {"population", "behaviour", behaviour<&S::population, &P::behaviour>()},
      {"population", "preference_noise_sd", num<&S::population, &P::preference_noise_sd>({0.0, 1.0}), 0, "",
       Stored::always, Range{0.0, 0.3}},
      {"population", "slider_step", num<&S::population, &P::slider_step>({1e-6, 1.0})},
      {"population", "model",
       ChoiceParam{[](const Study& s) {
                     return std::string(kParticipantModels[s.population.model == ParticipantModel::own_judgement]);
                   },
                   [](Study& s, const std::string& name) {
                     if (name != kParticipantModels[0] && name != kParticipantModels[1]) return false;
                     s.population.model =
                         name == kParticipantModels[0] ? ParticipantModel::disuse : ParticipantModel::own_judgement;
                     return true;
                   },
                   kParticipantModels},
       17, "disuse | own-judgement (docs/population.md)", Stored::unless_default},
      {"population", "follow_rate",
       distribution<&S::population, &P::follow_rate>(kUnitKinds, {0.0, 1.0}, "a rate in [0, 1]"), 3,
       "rho of own-judgement: follows with probability rho * t", Stored::unless_default, Range{0.0, 1.0}},
      {"population", "trust_report",
       ChoiceParam{
           [](const Study& s) { return std::string(kTrustReports[s.population.trust_report == TrustReport::authors]); },
           [](Study& s, const std::string& name) {
             if (name != kTrustReports[0] && name != kTrustReports[1]) return false;
             s.population.trust_report = name == kTrustReports[0] ? TrustReport::model : TrustReport::authors;
             return true;
           },
           kTrustReports},
       8, "model | authors: which trust is reported and which governs the choice", Stored::unless_default},

      // The participant model family (docs/population.md §1.1): three weights, conflict-discounted reliance,
      // perceived-scan noise. Written only when set, so a population without them keeps its files' bytes.
      {"population", "choice_weight_shift", num<&S::population, &P::choice_weight_shift>({-1.0, 1.0}), 1,
       "choosing health weight = stated + shift + N(0, sd)", Stored::if_set, Range{-0.5, 0.3}},
      {"population", "choice_weight_sd", num<&S::population, &P::choice_weight_sd>({0.0, 1.0}), 4, "", Stored::if_set,
       Range{0.0, 0.3}},
      {"population", "judge_weight_shift", num<&S::population, &P::judge_weight_shift>({-1.0, 1.0}), 2,
       "judging health weight (success, trust) likewise", Stored::if_set, Range{-0.5, 0.3}},
      {"population", "judge_weight_sd", num<&S::population, &P::judge_weight_sd>({0.0, 1.0}), 5, "", Stored::if_set,
       Range{0.0, 0.3}},
      {"population", "discount_slope", num<&S::population, &P::discount_slope>({0.0, 1e3}), 6,
       "follow probability x 2/(1 + exp(slope * conflict))", Stored::if_set, Range{0.0, 3.0}},
      {"population", "scan_noise_sd", num<&S::population, &P::scan_noise_sd>({0.0, 10.0}), 7,
       "perceived scan: logit + N(0, sd)", Stored::if_set, Range{0.0, 3.0}},

      {"testbed", "completion_url", text<&S::testbed, &TB::completion_url>(url_problem), 3,
       "recruitment redirect after the last save; empty: none"},
      {"testbed", "pilot", flag<&S::testbed, &TB::pilot>(), 15, "every participant is a pilot (kept apart)"},
      {"testbed", "deploy_wait_s", num<&S::testbed, &TB::deploy_wait_s>({0.0, 120.0}), 7,
       "s the page waits while the armored robot deploys (the paper: about 15)", Stored::unless_default},
      {"testbed", "search_wait_s", num<&S::testbed, &TB::search_wait_s>({0.0, 120.0}), 7,
       "s the page waits for a search", Stored::unless_default},
      {"testbed", "max_participants", integer<&S::testbed, &TB::max_participants>(1, 1000000), 5,
       "enrolments beyond it: 503 study_full (non-pilot, not declined, not excluded)", Stored::never},
      {"testbed", "fast_answer_ms", integer<&S::testbed, &TB::fast_answer_ms>(0, 600000), 8,
       "flag_fast: median gap between stored answers below it (ms; 0: off)", Stored::never},
      {"testbed", "flag_hidden_s", num<&S::testbed, &TB::flag_hidden_s>({0.0, 86400.0}), 9,
       "flag_hidden: the page hidden longer than this in all (s; 0: off)", Stored::never},
      {"testbed", "devices",
       ChoiceParam{[](const Study& s) { return std::string(to_string(s.testbed.devices)); },
                   [](Study& s, const std::string& name) {
                     if (name != kDevices[0] && name != kDevices[1]) return false;
                     s.testbed.devices = name == kDevices[0] ? Devices::any : Devices::desktop;
                     return true;
                   },
                   kDevices},
       13, "any | desktop (phones and tablets: a \"please use a computer\" page)", Stored::never},
      {"testbed", "consent_text", text<&S::testbed, &TB::consent_text>()},
      {"testbed", "instructions_text", text<&S::testbed, &TB::instructions_text>()},
      {"testbed", "debrief_text", text<&S::testbed, &TB::debrief_text>()},
      // Who runs the study and how a participant finishes it (issue 23; docs/api.md, "Before a real study"): on
      // the consent page and the last page; `tava serve` warns at start when contact or ethics_approval is empty.
      {"testbed", "contact", text<&S::testbed, &TB::contact>(), 1,
       "the researcher's contact (e-mail), under the consent text", Stored::unless_default},
      {"testbed", "institution", text<&S::testbed, &TB::institution>(), 1, "the institution running the study",
       Stored::unless_default},
      {"testbed", "ethics_approval", text<&S::testbed, &TB::ethics_approval>(), 1,
       "the ethics committee and approval number", Stored::unless_default},
      {"testbed", "completion_code", text<&S::testbed, &TB::completion_code>(completion_code_problem), 1,
       "the code the last page shows; {completion_code} in completion_url is replaced by it", Stored::unless_default},
      {"testbed", "comprehension", Structured::comprehension},
  };
  return table;
}

constexpr Section kSections[] = {{"", ""},
                                 {"model", "the robot's model (docs: model.md)"},
                                 {"world", "what the participant experiences"},
                                 {"layout", ""},
                                 {"robot", ""},
                                 {"design", ""},
                                 {"population", "simulated participants only"},
                                 {"testbed", "the browser testbed and the experiment server (tava serve)"}};

std::string distribution_toml(const Distribution& d) {
  const DistributionKind& k = distribution_kind(d.kind);
  std::string text = std::string("{ distribution = \"") + k.name + "\", " + k.a.key + " = " + number(d.a);
  if (k.b.key != nullptr) text += std::string(", ") + k.b.key + " = " + number(d.b);
  return text + " }";
}

std::string structured_text(Structured which, const Study& s) {
  std::string o;
  switch (which) {
    case Structured::layout_seeds:
      o = "[";
      for (std::size_t i = 0; i < s.layout_seeds.size(); ++i) o += (i ? ", " : "") + std::to_string(s.layout_seeds[i]);
      return o + "]";
    case Structured::strategies:
      o = "[";
      for (std::size_t i = 0; i < s.strategies.size(); ++i)
        o += (i ? ", " : "") + quoted(std::string(to_string(s.strategies[i])));
      return o + "]";
    case Structured::latin_square:
      o = "[";
      for (std::size_t r = 0; r < s.latin_square.size(); ++r) {
        o += (r ? ", " : "") + std::string("[");
        for (std::size_t c = 0; c < s.latin_square[r].size(); ++c)
          o += (c ? ", " : "") + std::to_string(s.latin_square[r][c]);
        o += "]";
      }
      return o + "]";
    case Structured::population_weights: {
      if (!s.population.weights) return "";
      o = "{ distribution = \"dirichlet\", mean = [";
      for (std::size_t k = 0; k < s.population.weights->mean.size(); ++k)
        o += (k ? ", " : "") + number(s.population.weights->mean[k]);
      return o + "], concentration = " + number(s.population.weights->concentration) + " }";
    }
    case Structured::comprehension: {
      if (s.testbed.comprehension.empty()) return "[]";
      for (const auto& q : s.testbed.comprehension) {
        o += "\n[[testbed.comprehension]]   # answered correctly before the first mission\nid = " + quoted(q.id) +
             "\nquestion = " + quoted(q.question) + "\noptions = [";
        for (std::size_t i = 0; i < q.options.size(); ++i) o += (i ? ", " : "") + quoted(q.options[i]);
        o += "]\nanswer = " + quoted(q.answer) + "\n";
      }
      return o;
    }
  }
  return o;
}

struct TextOf {
  const Study& s;
  std::string operator()(const NumberParam& p) const { return number(p.cref(s)); }
  std::string operator()(const IntegerParam& p) const { return std::to_string(p.cref(s)); }
  std::string operator()(const TextParam& p) const { return quoted(p.cref(s)); }
  std::string operator()(const FlagParam& p) const { return p.cref(s) ? "true" : "false"; }
  std::string operator()(const ChoiceParam& p) const { return quoted(p.get(s)); }
  std::string operator()(const DistributionParam& p) const { return distribution_toml(p.cref(s)); }
  std::string operator()(Structured which) const { return structured_text(which, s); }
};

}  // namespace

std::span<const Section> study_sections() {
  return kSections;
}
std::span<const Param> study_params() {
  return param_table();
}

bool paper_task_key(const Param& param) {
  static const std::set<std::string> keys{"model.health_cost", "model.time_cost", "testbed.deploy_wait_s",
                                          "testbed.search_wait_s", "population.health_weight"};
  return param.section == "world" || keys.count(param.path()) > 0;
}

std::string param_text(const Param& param, const Study& study) {
  return std::visit(TextOf{study}, param.value);
}

void validate_param(const Param& param, const Study& s) {
  const std::string path = param.path();
  if (const auto* p = std::get_if<NumberParam>(&param.value)) require_in_range(path, p->cref(s), p->range);
  if (const auto* p = std::get_if<IntegerParam>(&param.value)) {
    const long v = p->cref(s);
    if (v < p->lo || v > p->hi) {
      throw InvalidInput(path + ": " + std::to_string(v) + " is outside [" + std::to_string(p->lo) + ", " +
                         std::to_string(p->hi) + "]");
    }
  }
  if (const auto* p = std::get_if<TextParam>(&param.value); p != nullptr && p->problem != nullptr) {
    const std::string problem = p->problem(p->cref(s));
    if (!problem.empty()) throw InvalidInput(path + ": " + problem);
  }
  if (const auto* p = std::get_if<DistributionParam>(&param.value)) {
    const Distribution& d = p->cref(s);
    d.validate(path);
    if (std::find(p->kinds.begin(), p->kinds.end(), d.kind) == p->kinds.end()) {
      std::string names;
      for (std::size_t i = 0; i < p->kinds.size(); ++i) {
        names += std::string(i == 0                     ? ""
                             : i + 1 == p->kinds.size() ? " or "
                                                        : ", ") +
                 "'" + distribution_kind(p->kinds[i]).name + "'";
      }
      throw InvalidInput(path + ": " + std::string(p->what) + " needs " + names);
    }
    if (d.kind == Distribution::Kind::constant) require_in_range(path + ".value", d.a, p->values);
    if (d.kind == Distribution::Kind::uniform) {
      require_in_range(path + ".low", d.a, p->values);
      require_in_range(path + ".high", d.b, p->values);
    }
  }
}

std::string unused_reason(const Param& param, const Study& s) {
  if (s.task_tables && paper_task_key(param)) {
    return "is a key of the paper's task; this study's costs are its [[objective]] tables and its weights "
           "population.weights";
  }
  if (s.population.weights && param.path() == "population.health_weight") {
    return "is not drawn: this study's weights are population.weights (Dirichlet over its objectives)";
  }
  return "";
}

// ---- TOML reading -------------------------------------------------------------------------------------

namespace {

Distribution read_distribution(TableReader& parent, const std::string& key, const Distribution& fallback) {
  TableReader t = parent.table(key);
  if (!t.present()) return fallback;
  const std::string kind = t.string("distribution", "");
  const DistributionKind* k = nullptr;
  std::string names;
  for (const auto& candidate : kDistributionKinds) {
    if (kind == candidate.name) k = &candidate;
    names += (names.empty() ? "" : ", ") + std::string(candidate.name);
  }
  if (k == nullptr) t.fail("distribution", "'" + kind + "' is not one of " + names);
  Distribution d{k->kind, t.number(k->a.key, k->a.fallback, k->a.range.lo, k->a.range.hi), 0.0};
  if (k->b.key != nullptr) d.b = t.number(k->b.key, k->b.fallback, k->b.range.lo, k->b.range.hi);
  t.finish();
  return d;
}

struct ReadState {
  bool seeds_given = false;
};

void read_structured(TableReader& t, Structured which, const std::string& key, Study& s, ReadState& state) {
  switch (which) {
    case Structured::layout_seeds:
      if (const toml::array* seeds = t.array(key)) {
        state.seeds_given = true;
        s.layout_seeds.clear();
        for (const auto& v : *seeds) {
          if (!v.is_integer() || v.value<long>().value() < 0) t.fail(key, "must be a list of non-negative integers");
          s.layout_seeds.push_back(static_cast<std::uint64_t>(v.value<long>().value()));
        }
      }
      return;
    case Structured::strategies:
      if (const toml::array* names = t.array(key)) {
        s.strategies.clear();
        for (const auto& v : *names) {
          const auto name = v.value<std::string>();
          const auto strategy = name ? strategy_from_string(*name) : std::nullopt;
          if (!strategy) {
            t.fail(key, "'" + name.value_or("?") +
                            "' is not one of non-learner, non-adaptive-learner, adaptive-learner, aligned");
          }
          s.strategies.push_back(*strategy);
        }
      }
      return;
    case Structured::latin_square:
      if (const toml::array* rows = t.array(key)) {
        s.latin_square.clear();
        for (const auto& row : *rows) {
          if (!row.is_array()) t.fail(key, "must be a list of lists of strategy indices");
          std::vector<int> order;
          for (const auto& v : *row.as_array()) {
            if (!v.is_integer()) t.fail(key, "must be a list of lists of strategy indices");
            order.push_back(static_cast<int>(v.value<long>().value()));
          }
          s.latin_square.push_back(order);
        }
      } else if (s.strategies.size() != 3) {  // default: the cyclic Latin square of the strategies
        s.latin_square.clear();
        const auto k = static_cast<int>(s.strategies.size());
        for (int r = 0; r < k; ++r) {
          std::vector<int> order;
          for (int c = 0; c < k; ++c) order.push_back((r + c) % k);
          s.latin_square.push_back(order);
        }
      }
      return;
    case Structured::population_weights: {
      TableReader w = t.table(key);
      if (!w.present()) return;
      const std::string kind = w.string("distribution", "");
      if (kind != "dirichlet") w.fail("distribution", "'" + kind + "' is not 'dirichlet'");
      WeightsDistribution d;
      const toml::array* mean = w.array("mean");
      if (mean == nullptr) w.fail("mean", "is required: one mean weight per objective");
      for (const auto& v : *mean) {
        if (!v.is_number()) w.fail("mean", "must be a list of numbers");
        d.mean.push_back(v.value<double>().value());
      }
      d.concentration = w.number("concentration", d.concentration, 1e-3, 1e6);
      w.finish();
      s.population.weights = std::move(d);
      return;
    }
    case Structured::comprehension:
      if (const toml::array* questions = t.array(key)) {
        s.testbed.comprehension.clear();
        for (std::size_t i = 0; i < questions->size(); ++i) {
          const toml::node& node = *questions->get(i);
          if (!node.is_table()) t.fail(key, "must be a list of tables ([[testbed.comprehension]])");
          TableReader q(node.as_table(), t.where(key) + "[" + std::to_string(i + 1) + "]", t.source());
          ComprehensionQuestion question;
          question.id = q.string("id", "");
          question.question = q.string("question", "");
          question.options = q.strings("options", {});
          question.answer = q.string("answer", "");
          q.finish();
          s.testbed.comprehension.push_back(std::move(question));
        }
      }
      return;
  }
}

struct ReadOne {
  TableReader& t;
  const std::string& key;
  Study& s;
  ReadState& state;
  void operator()(const NumberParam& p) const { p.ref(s) = t.number(key, p.cref(s), p.range.lo, p.range.hi); }
  void operator()(const IntegerParam& p) const { p.ref(s) = static_cast<int>(t.integer(key, p.cref(s), p.lo, p.hi)); }
  void operator()(const TextParam& p) const { p.ref(s) = t.string(key, p.cref(s)); }
  void operator()(const FlagParam& p) const { p.ref(s) = t.boolean(key, p.cref(s)); }
  void operator()(const ChoiceParam& p) const {
    const std::string name = t.string(key, p.get(s));
    if (!p.set(s, name)) t.fail(key, "'" + name + "' is not one of " + names_text(p.names));
  }
  void operator()(const DistributionParam& p) const { p.ref(s) = read_distribution(t, key, p.cref(s)); }
  void operator()(Structured which) const { read_structured(t, which, key, s, state); }
};

void read_param(TableReader& reader, const Param& param, Study& study, ReadState& read_state) {
  const std::string key(param.key);
  std::visit(ReadOne{reader, key, study, read_state}, param.value);
}

// [[questionnaire]] tables: each replaces the base's questionnaire of its id, is added after them, or with
// `remove = true` drops the base's.
void read_questionnaires(TableReader& top, std::vector<Questionnaire>& list) {
  const toml::array* tables = top.array("questionnaire");
  if (tables == nullptr) return;
  for (std::size_t i = 0; i < tables->size(); ++i) {
    const toml::node& node = *tables->get(i);
    if (!node.is_table()) top.fail("questionnaire", "must be a list of tables ([[questionnaire]])");
    TableReader t(node.as_table(), "questionnaire[" + std::to_string(i + 1) + "]", top.source());
    const bool remove = t.boolean("remove", false);
    const auto same = [&](const std::string& id) {
      return std::find_if(list.begin(), list.end(), [&](const auto& q) { return q.id == id; });
    };
    if (remove) {
      const std::string id = t.string("id", "");
      t.finish();
      const auto it = same(id);
      if (it == list.end()) t.fail("id", "'" + id + "' is not a questionnaire of the base study to remove");
      list.erase(it);
      continue;
    }
    Questionnaire q = read_questionnaire(t);
    t.finish();
    if (const auto it = same(q.id); it != list.end()) {
      *it = std::move(q);
    } else {
      list.push_back(std::move(q));
    }
  }
}

}  // namespace

Study parse_study(const std::string& toml_text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << source << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw InvalidInput(msg.str());
  }
  // A study file starts from a preset (`base = "exp1"` or "exp2", default exp2) and overrides keys.
  TableReader top(&root, "", source);
  Study s = preset(top.string("base", "exp2"));
  ReadState state;
  for (const Section& section : study_sections()) {
    TableReader table = section.name.empty() ? TableReader(nullptr, "", source) : top.table(std::string(section.name));
    TableReader& reader = section.name.empty() ? top : table;
    for (const Param& param : study_params()) {
      if (param.section == section.name) read_param(reader, param, s, state);
    }
    if (!section.name.empty()) table.finish();
  }
  read_questionnaires(top, s.questionnaires);
  s.task_tables = read_task(top);
  if (s.task_tables) {
    for (const Param& param : study_params()) {
      if (paper_task_key(param) && root.at_path(param.path())) {
        throw InvalidInput(source + ": " + param.path() +
                           ": belongs to the paper's task; this study's [[objective]] and [[action]] tables define "
                           "its costs and waits");
      }
    }
  }
  if (!state.seeds_given) {  // default: layout seeds 101, 102, … one per mission position
    s.layout_seeds.clear();
    for (std::size_t i = 0; i < s.strategies.size(); ++i) s.layout_seeds.push_back(101 + i);
  }
  top.finish();

  s.layout.sites = s.sites;
  try {
    s.validate();
  } catch (const InvalidInput& e) {
    throw InvalidInput(source + ": " + e.what());
  }
  return s;
}

Study load_study(const std::string& spec) {
  if (spec == "exp1" || spec == "exp2") {
    Study s = preset(spec);
    s.layout.sites = s.sites;
    return s;
  }
  if (spec.size() < 5 || spec.substr(spec.size() - 5) != ".toml") {
    throw InvalidInput("--study: '" + spec + "' is not a preset (exp1, exp2) or a .toml file");
  }
  return parse_study(read_text_file(spec), spec);
}

// ---- TOML writing -------------------------------------------------------------------------------------

std::string to_toml(const Study& s, bool operational) {
  static const Study defaults;
  std::string o = "# tava study file. Every key is optional: a missing key keeps the value of `base`.\n";
  o += "base = " + quoted(s.prior == "informed" ? "exp1" : "exp2") + "\n";
  for (const Section& section : study_sections()) {
    if (s.task_tables && section.name == "world") continue;  // paper_task_key
    if (!section.name.empty()) {
      o += "\n[" + std::string(section.name) + "]";
      if (!section.comment.empty()) {
        o += std::string(26 - section.name.size(), ' ') + "# " + std::string(section.comment);
      }
      o += "\n";
    }
    for (const Param& param : study_params()) {
      if (param.section != section.name) continue;
      if (!operational && param.stored == Stored::never) continue;
      if (s.task_tables && paper_task_key(param)) continue;
      const std::string value = param_text(param, s);
      if (value.empty()) continue;  // an optional structured key not given (population.weights)
      if (!operational && param.stored == Stored::unless_default && value == param_text(param, defaults)) continue;
      if (param.stored == Stored::if_set && value == param_text(param, defaults)) continue;
      const auto* structured = std::get_if<Structured>(&param.value);
      if (structured != nullptr && *structured == Structured::comprehension && !s.testbed.comprehension.empty()) {
        o += value;  // [[testbed.comprehension]] tables, after every other key of [testbed]
        continue;
      }
      o += std::string(param.key) + " = " + value;
      if (!param.comment.empty()) o += std::string(param.pad, ' ') + "# " + std::string(param.comment);
      o += "\n";
    }
  }
  if (s.task_tables) o += task_toml(*s.task_tables);
  {
    o += "\n# Questionnaires (docs/data.md): placement pre-experiment | pre-mission | post-mission | end; item types\n"
         "# likert (points, anchors) | slider (min, max, step, anchors) | choice (options) | number (min, max, step)\n"
         "# | text (max_length); reverse, required; scores: mean or sum of items -> column <questionnaire>_<score>.\n";
  }
  for (const auto& q : paper_battery()) {  // the base's that this study dropped
    if (s.questionnaire(q.id) == nullptr) o += "\n[[questionnaire]]\nid = " + quoted(q.id) + "\nremove = true\n";
  }
  for (const auto& q : s.questionnaires) o += questionnaire_toml(q);
  return o;
}

// ---- trust population ---------------------------------------------------------------------------------

TrustPopulation load_trust_population(const Population& population, const TrustBounds& bounds) {
  std::vector<std::pair<std::string, std::string>> documents;  // (source, JSON text)
  if (population.trust_params == "bhat2022") {
    for (const auto& [name, text] : embedded::bhat2022_trust_params()) documents.emplace_back("bhat2022/" + name, text);
  } else {
    documents.emplace_back(population.trust_params, read_text_file(population.trust_params));
  }
  TrustPopulation result;
  result.source = population.trust_params;
  const auto lo = bounds.lower(), hi = bounds.upper();
  for (const auto& [source, text] : documents) {
    nlohmann::json doc;
    try {
      doc = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw InvalidInput(source + ": not valid JSON (" + e.what() + ")");
    }
    const char* keys[4] = {"Alpha", "Beta", "ws", "wf"};
    for (const char* key : keys) {
      if (!doc.contains(key) || !doc[key].is_array()) throw InvalidInput(source + ": needs a list \"" + key + "\"");
      if (doc[key].size() != doc["Alpha"].size()) throw InvalidInput(source + ": the four lists differ in length");
      for (const auto& v : doc[key]) {
        if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() <= 0) {
          throw InvalidInput(source + ": \"" + key + "\" holds " + v.dump() + ", expected positive numbers");
        }
      }
    }
    for (std::size_t i = 0; i < doc["Alpha"].size(); ++i) {
      double x[4];
      bool outside = false;
      for (int k = 0; k < 4; ++k) {
        x[k] = doc[keys[k]][i].get<double>();
        outside = outside || x[k] < lo[k] || x[k] > hi[k];
      }
      if (outside && population.out_of_bounds == "reject") {
        ++result.rejected;
        continue;
      }
      if (outside) ++result.clamped;
      for (int k = 0; k < 4; ++k) x[k] = std::clamp(x[k], lo[k], hi[k]);
      result.members.push_back({x[0], x[1], x[2], x[3]});
    }
  }
  if (result.members.empty()) throw InvalidInput("population.trust_params: no members left after the bounds rule");
  return result;
}

}  // namespace tava::study

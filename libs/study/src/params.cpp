// The study file's parameter descriptors (params.hpp): the one table of keys, their texts and their checks.
#include "tava/study/params.hpp"

#include <algorithm>
#include <cctype>
#include <set>

#include "distributions_toml.hpp"
#include "tava/core/error.hpp"
#include "toml_io.hpp"

namespace tava::study {

using toml_io::number;
using toml_io::quoted;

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
// A participant-facing text (TextParam::shown).
template <auto... Path>
constexpr TextParam shown(std::string (*problem)(const std::string&) = nullptr) {
  return {&Member<Path...>::get, &Member<Path...>::get, problem, true};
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
      {"testbed", "timeout_min", num<&S::testbed, &TB::timeout_min>({0.01, 10080.0}), 6,
       "a participant silent this long (min) is timed out: row and place freed, 410 timed_out", Stored::never},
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
      {"testbed", "consent_text", shown<&S::testbed, &TB::consent_text>()},
      {"testbed", "instructions_text", shown<&S::testbed, &TB::instructions_text>()},
      {"testbed", "debrief_text", shown<&S::testbed, &TB::debrief_text>()},
      // Who runs the study and how a participant finishes it (issue 23; docs/api.md, "Before a real study"): on
      // the consent page and the last page; `tava serve` warns at start when contact or ethics_approval is empty.
      {"testbed", "contact", shown<&S::testbed, &TB::contact>(), 1,
       "the researcher's contact (e-mail), under the consent text", Stored::unless_default},
      {"testbed", "institution", shown<&S::testbed, &TB::institution>(), 1, "the institution running the study",
       Stored::unless_default},
      {"testbed", "ethics_approval", shown<&S::testbed, &TB::ethics_approval>(), 1,
       "the ethics committee and approval number", Stored::unless_default},
      {"testbed", "completion_code", shown<&S::testbed, &TB::completion_code>(completion_code_problem), 1,
       "the code the last page shows; {completion_code} in completion_url is replaced by it", Stored::unless_default},
      {"testbed", "screened_out_code", text<&S::testbed, &TB::screened_out_code>(completion_code_problem), 1,
       "the code of a participant screened out (declined consent, or comprehension_attempts used up)", Stored::never},
      {"testbed", "comprehension_attempts", integer<&S::testbed, &TB::comprehension_attempts>(0, 100), 1,
       "wrong comprehension answers this many times: screened out (screened_out_code); 0: no limit",
       Stored::unless_default},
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
                 "'" + std::string(distribution_kind_name(p->kinds[i])) + "'";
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

}  // namespace tava::study

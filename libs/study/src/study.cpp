#include "tava/study/study.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "embedded_data.hpp"
#include "tava/core/error.hpp"
#include "tava/study/measures.hpp"
#include "tava/study/prior_file.hpp"

namespace tava::study {

// ---- distributions -----------------------------------------------------------------------------------

double Distribution::sample(Rng& rng) const {
  switch (kind) {
    case Kind::constant: return a;
    case Kind::uniform: return a + (b - a) * rng.uniform();
    case Kind::beta: return rng.beta(a * b, (1.0 - a) * b);
    case Kind::gamma: {
      const double shape = (a / b) * (a / b);
      return rng.gamma(shape) * (a / shape);
    }
  }
  return a;
}

double Distribution::mean() const { return kind == Kind::uniform ? 0.5 * (a + b) : a; }

void Distribution::validate(const std::string& what) const {
  switch (kind) {
    case Kind::constant: require_in_range(what + ".value", a, -1e9, 1e9); return;
    case Kind::uniform:
      require_in_range(what + ".low", a, -1e9, 1e9);
      require_in_range(what + ".high", b, a, 1e9);
      return;
    case Kind::beta:
      require_in_range(what + ".mean", a, 1e-6, 1.0 - 1e-6);
      require_in_range(what + ".concentration", b, 1e-3, 1e6);
      return;
    case Kind::gamma:
      require_in_range(what + ".mean", a, 1e-9, 1e9);
      require_in_range(what + ".sd", b, 1e-9, 1e9);
      return;
  }
}

// ---- validation ---------------------------------------------------------------------------------------

void Study::validate() const {
  if (name.empty()) throw InvalidInput("study: name must not be empty");
  if (sites < 1 || sites > 10000) throw InvalidInput("sites: " + std::to_string(sites) + " is outside [1, 10000]");
  model.validate();
  layout.validate();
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
  if (prior.empty()) throw InvalidInput("robot.prior: must be uniform, informed or a prior file");
  if (trust_prior != "population") throw InvalidInput("model.trust_prior: '" + trust_prior + "' is not 'population'");
  testbed.validate();
  population.health_weight.validate("population.health_weight");
  population.kappa.validate("population.kappa");
  require_in_range("population.preference_noise_sd", population.preference_noise_sd, 0.0, 1.0);
  require_in_range("population.slider_step", population.slider_step, 1e-6, 1.0);
  if (population.out_of_bounds != "clamp" && population.out_of_bounds != "reject") {
    throw InvalidInput("population.out_of_bounds: '" + population.out_of_bounds + "' is not 'clamp' or 'reject'");
  }
  const auto& hw = population.health_weight;
  if (hw.kind == Distribution::Kind::constant) require_in_range("population.health_weight.value", hw.a, 0.0, 1.0);
  if (hw.kind == Distribution::Kind::uniform) {
    require_in_range("population.health_weight.low", hw.a, 0.0, 1.0);
    require_in_range("population.health_weight.high", hw.b, 0.0, 1.0);
  }
  if (hw.kind == Distribution::Kind::gamma) {
    throw InvalidInput("population.health_weight: a weight in [0, 1] needs 'constant', 'uniform' or 'beta'");
  }
  if (population.kappa.kind == Distribution::Kind::beta) {
    throw InvalidInput("population.kappa: use 'constant', 'uniform' or 'gamma'");
  }
}

// ---- testbed ------------------------------------------------------------------------------------------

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
      muir_items{"To what extent can the agent's behavior be predicted from site to site?",
                 "To what extent can you count on the agent to do its job?",
                 "What degree of faith do you have that the agent will cope with future missions?",
                 "How dependable were the agent's recommendations?",
                 "How reliable were the agent's recommendations?",
                 "To what extent did the agent perform its function properly?",
                 "To what extent did the agent understand what you care about?",
                 "To what extent were the agent's recommendations in your interest?",
                 "Overall, how much do you trust the agent?"},
      reliance_items{"I would rely on this agent's recommendations in a future mission.",
                     "I would follow this agent's recommendations without checking the scan myself.",
                     "I would choose this agent again as a teammate.",
                     "I would use this agent's recommendations when time is short.",
                     "I would depend on this agent when my health is at stake.",
                     "I would recommend this agent to a colleague."},
      comprehension{{"scan", "What does the drone's scan tell you?",
                     {"The chance that a threat is at the site", "Where the next site is", "How much health you have"},
                     "The chance that a threat is at the site"},
                    {"armored", "What does the armored robot do?",
                     {"It protects you from a threat but takes extra time", "It makes the search faster",
                      "It removes every threat of the town"},
                     "It protects you from a threat but takes extra time"},
                    {"slider", "When do you report your trust in the agent?",
                     {"After every site", "Only at the end of the mission", "Never"},
                     "After every site"}} {}

void Testbed::validate() const {
  if (!completion_url.empty() && completion_url.rfind("https://", 0) != 0 && completion_url.rfind("http://", 0) != 0) {
    throw InvalidInput("testbed.completion_url: '" + completion_url + "' must start with https:// or http:// (or be empty)");
  }
  if (max_participants < 1 || max_participants > 1000000) {
    throw InvalidInput("testbed.max_participants: " + std::to_string(max_participants) + " is outside [1, 1000000]");
  }
  if (fast_answer_ms < 0 || fast_answer_ms > 600000) {
    throw InvalidInput("testbed.fast_answer_ms: " + std::to_string(fast_answer_ms) + " is outside [0, 600000]");
  }
  if (muir_items.size() != kMuirItems) {
    throw InvalidInput("testbed.muir_items: has " + std::to_string(muir_items.size()) + " items, needs exactly " +
                       std::to_string(kMuirItems));
  }
  if (reliance_items.size() != kRelianceItems) {
    throw InvalidInput("testbed.reliance_items: has " + std::to_string(reliance_items.size()) +
                       " items, needs exactly " + std::to_string(kRelianceItems));
  }
  std::set<std::string> ids;
  for (const auto& q : comprehension) {
    if (q.id.empty()) throw InvalidInput("testbed.comprehension: every question needs an id");
    if (!ids.insert(q.id).second) throw InvalidInput("testbed.comprehension: id '" + q.id + "' appears twice");
    if (q.options.size() < 2) throw InvalidInput("testbed.comprehension." + q.id + ".options: needs at least 2 options");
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

// ---- TOML reading -------------------------------------------------------------------------------------

namespace {

// Reads the keys of one table and rejects the ones it did not read (typos are errors, not silent defaults).
class TableReader {
 public:
  TableReader(const toml::table* table, std::string path, std::string source)
      : table_(table), path_(std::move(path)), source_(std::move(source)) {}

  [[nodiscard]] bool present() const { return table_ != nullptr; }

  double number(const std::string& key, double fallback, double lo, double hi) {
    const toml::node* node = get(key);
    if (node == nullptr) return fallback;
    std::optional<double> v = node->value<double>();
    if (!node->is_number() || !v) fail(key, "must be a number");
    require_in_range(where(key), *v, lo, hi);
    return *v;
  }
  long integer(const std::string& key, long fallback, long lo, long hi) {
    const toml::node* node = get(key);
    if (node == nullptr) return fallback;
    if (!node->is_integer()) fail(key, "must be an integer");
    const auto v = node->value<long>().value();
    if (v < lo || v > hi) {
      fail(key, std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v;
  }
  std::string string(const std::string& key, const std::string& fallback) {
    const toml::node* node = get(key);
    if (node == nullptr) return fallback;
    if (!node->is_string()) fail(key, "must be a string");
    return node->value<std::string>().value();
  }
  bool boolean(const std::string& key, bool fallback) {
    const toml::node* node = get(key);
    if (node == nullptr) return fallback;
    if (!node->is_boolean()) fail(key, "must be true or false");
    return node->value<bool>().value();
  }
  // A list of strings; `fallback` when the key is absent.
  std::vector<std::string> strings(const std::string& key, const std::vector<std::string>& fallback) {
    const toml::array* list = array(key);
    if (list == nullptr) return fallback;
    std::vector<std::string> out;
    for (const auto& v : *list) {
      if (!v.is_string()) fail(key, "must be a list of strings");
      out.push_back(v.value<std::string>().value());
    }
    return out;
  }
  const toml::array* array(const std::string& key) {
    const toml::node* node = get(key);
    if (node == nullptr) return nullptr;
    if (!node->is_array()) fail(key, "must be a list");
    return node->as_array();
  }
  TableReader table(const std::string& key) {
    const toml::node* node = get(key);
    if (node != nullptr && !node->is_table()) fail(key, "must be a table");
    return {node == nullptr ? nullptr : node->as_table(), where(key), source_};
  }
  // Throws for keys that were not read.
  void finish() const {
    if (table_ == nullptr) return;
    for (const auto& [key, value] : *table_) {
      if (!seen_.count(std::string(key.str()))) {
        throw InvalidInput(source_ + ": unknown key '" + where(std::string(key.str())) +
                           "' (see `tava simulate --print-study exp2` for the keys)");
      }
    }
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InvalidInput(source_ + ": " + where(key) + ": " + what);
  }
  [[nodiscard]] std::string where(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  const toml::node* get(const std::string& key) {
    seen_.insert(key);
    return table_ == nullptr ? nullptr : table_->get(key);
  }
  const toml::table* table_;
  std::string path_, source_;
  std::set<std::string> seen_;
};

Distribution read_distribution(TableReader& parent, const std::string& key, const Distribution& fallback) {
  TableReader t = parent.table(key);
  if (!t.present()) return fallback;
  const std::string kind = t.string("distribution", "");
  Distribution d;
  if (kind == "constant") {
    d = Distribution::constant(t.number("value", 0.0, -1e9, 1e9));
  } else if (kind == "uniform") {
    d = {Distribution::Kind::uniform, t.number("low", 0.0, -1e9, 1e9), t.number("high", 1.0, -1e9, 1e9)};
  } else if (kind == "beta") {
    d = Distribution::beta(t.number("mean", 0.5, 0.0, 1.0), t.number("concentration", 2.0, 0.0, 1e6));
  } else if (kind == "gamma") {
    d = {Distribution::Kind::gamma, t.number("mean", 1.0, 0.0, 1e9), t.number("sd", 1.0, 0.0, 1e9)};
  } else {
    t.fail("distribution", "'" + kind + "' is not one of constant, uniform, beta, gamma");
  }
  t.finish();
  return d;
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
  s.name = top.string("name", s.name);
  s.description = top.string("description", s.description);
  s.sites = static_cast<int>(top.integer("sites", s.sites, 1, 10000));

  TableReader model = top.table("model");
  s.model.kappa = model.number("kappa", s.model.kappa, 0.0, 1e6);
  s.model.gamma = model.number("gamma", s.model.gamma, 0.0, 1.0);
  s.model.grid_step = model.number("grid_step", s.model.grid_step, 1e-4, 1.0);
  s.costs.health_cost = model.number("health_cost", s.costs.health_cost, 0.0, 1e6);
  s.costs.time_cost = model.number("time_cost", s.costs.time_cost, 0.0, 1e6);
  const std::string behaviour = model.string("behaviour", std::string(to_string(s.model.behaviour)));
  if (auto b = behaviour_model_from_string(behaviour)) s.model.behaviour = *b;
  else model.fail("behaviour", "'" + behaviour + "' is not one of brd, reverse-psychology, disuse");
  const std::string irl = model.string("irl_trust", std::string(to_string(s.model.irl_trust)));
  if (irl == "last-report") s.model.irl_trust = IrlTrust::last_report;
  else if (irl == "estimate") s.model.irl_trust = IrlTrust::estimate;
  else model.fail("irl_trust", "'" + irl + "' is not 'last-report' or 'estimate'");
  const std::string estimation = model.string("trust_estimation", "mle");
  if (estimation == "mle") s.model.trust.estimation = TrustEstimation::maximum_likelihood;
  else if (estimation == "map") s.model.trust.estimation = TrustEstimation::maximum_a_posteriori;
  else model.fail("trust_estimation", "'" + estimation + "' is not 'mle' or 'map'");
  s.trust_prior = model.string("trust_prior", s.trust_prior);
  auto& tf = s.model.trust;
  tf.bounds.shape_lo = model.number("shape_lower", tf.bounds.shape_lo, 1e-6, 1e6);
  tf.bounds.shape_hi = model.number("shape_upper", tf.bounds.shape_hi, 1e-6, 1e6);
  tf.bounds.rate_lo = model.number("rate_lower", tf.bounds.rate_lo, 1e-6, 1e6);
  tf.bounds.rate_hi = model.number("rate_upper", tf.bounds.rate_hi, 1e-6, 1e6);
  tf.report_floor = model.number("report_floor", tf.report_floor, 1e-9, 0.5);
  tf.report_ceiling = model.number("report_ceiling", tf.report_ceiling, 0.5, 1.0 - 1e-9);
  tf.initial_v_s = model.number("initial_v_s", tf.initial_v_s, 1e-6, 1e6);
  tf.initial_v_f = model.number("initial_v_f", tf.initial_v_f, 1e-6, 1e6);
  tf.gradient_tolerance = model.number("gradient_tolerance", tf.gradient_tolerance, 1e-14, 1.0);
  model.finish();

  TableReader world = top.table("world");
  s.costs.health_loss = world.number("health_loss", s.costs.health_loss, 0.0, 1e6);
  s.costs.start_health = world.number("start_health", s.costs.start_health, 1e-9, 1e9);
  s.costs.search_time_s = world.number("search_time_s", s.costs.search_time_s, 0.0, 1e6);
  s.costs.deploy_time_s = world.number("deploy_time_s", s.costs.deploy_time_s, 0.0, 1e6);
  s.costs.time_budget_s = world.number("time_budget_s", s.costs.time_budget_s, 1e-9, 1e9);
  world.finish();

  TableReader layout = top.table("layout");
  s.layout.threat_fraction = layout.number("threat_fraction", s.layout.threat_fraction, 0.0, 1.0);
  s.layout.prior_threat = layout.number("prior_threat", s.layout.prior_threat, 0.0, 1.0);
  s.layout.scan_a = layout.number("scan_a", s.layout.scan_a, 1e-3, 1e6);
  s.layout.scan_b = layout.number("scan_b", s.layout.scan_b, 1e-3, 1e6);
  const toml::array* seeds = layout.array("seeds");
  if (seeds != nullptr) {
    s.layout_seeds.clear();
    for (const auto& v : *seeds) {
      if (!v.is_integer() || v.value<long>().value() < 0) layout.fail("seeds", "must be a list of non-negative integers");
      s.layout_seeds.push_back(static_cast<std::uint64_t>(v.value<long>().value()));
    }
  }
  layout.finish();

  TableReader robot = top.table("robot");
  s.prior = robot.string("prior", s.prior);
  if (const toml::array* names = robot.array("strategies")) {
    s.strategies.clear();
    for (const auto& v : *names) {
      const auto name = v.value<std::string>();
      const auto strategy = name ? strategy_from_string(*name) : std::nullopt;
      if (!strategy) {
        robot.fail("strategies", "'" + name.value_or("?") +
                                     "' is not one of non-learner, non-adaptive-learner, adaptive-learner, aligned");
      }
      s.strategies.push_back(*strategy);
    }
  }
  robot.finish();

  TableReader design = top.table("design");
  if (const toml::array* rows = design.array("latin_square")) {
    s.latin_square.clear();
    for (const auto& row : *rows) {
      if (!row.is_array()) design.fail("latin_square", "must be a list of lists of strategy indices");
      std::vector<int> order;
      for (const auto& v : *row.as_array()) {
        if (!v.is_integer()) design.fail("latin_square", "must be a list of lists of strategy indices");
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
  design.finish();
  if (seeds == nullptr) {  // default: layout seeds 101, 102, … one per mission position
    s.layout_seeds.clear();
    for (std::size_t i = 0; i < s.strategies.size(); ++i) s.layout_seeds.push_back(101 + i);
  }

  TableReader pop = top.table("population");
  s.population.trust_params = pop.string("trust_params", s.population.trust_params);
  s.population.out_of_bounds = pop.string("out_of_bounds", s.population.out_of_bounds);
  s.population.health_weight = read_distribution(pop, "health_weight", s.population.health_weight);
  s.population.kappa = read_distribution(pop, "kappa", s.population.kappa);
  const std::string pb = pop.string("behaviour", std::string(to_string(s.population.behaviour)));
  if (auto b = behaviour_model_from_string(pb)) s.population.behaviour = *b;
  else pop.fail("behaviour", "'" + pb + "' is not one of brd, reverse-psychology, disuse");
  s.population.preference_noise_sd = pop.number("preference_noise_sd", s.population.preference_noise_sd, 0.0, 1.0);
  s.population.slider_step = pop.number("slider_step", s.population.slider_step, 1e-6, 1.0);
  pop.finish();

  TableReader testbed = top.table("testbed");
  Testbed& tb = s.testbed;
  tb.completion_url = testbed.string("completion_url", tb.completion_url);
  tb.consent_text = testbed.string("consent_text", tb.consent_text);
  tb.instructions_text = testbed.string("instructions_text", tb.instructions_text);
  tb.debrief_text = testbed.string("debrief_text", tb.debrief_text);
  tb.muir_items = testbed.strings("muir_items", tb.muir_items);
  tb.reliance_items = testbed.strings("reliance_items", tb.reliance_items);
  tb.pilot = testbed.boolean("pilot", tb.pilot);
  tb.max_participants = static_cast<int>(testbed.integer("max_participants", tb.max_participants, 1, 1000000));
  tb.fast_answer_ms = static_cast<int>(testbed.integer("fast_answer_ms", tb.fast_answer_ms, 0, 600000));
  if (const toml::array* questions = testbed.array("comprehension")) {
    tb.comprehension.clear();
    for (std::size_t i = 0; i < questions->size(); ++i) {
      const toml::node& node = *questions->get(i);
      if (!node.is_table()) testbed.fail("comprehension", "must be a list of tables ([[testbed.comprehension]])");
      TableReader q(node.as_table(), testbed.where("comprehension") + "[" + std::to_string(i + 1) + "]", source);
      ComprehensionQuestion question;
      question.id = q.string("id", "");
      question.question = q.string("question", "");
      question.options = q.strings("options", {});
      question.answer = q.string("answer", "");
      q.finish();
      tb.comprehension.push_back(std::move(question));
    }
  }
  testbed.finish();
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

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (c == '\r') out += "\\r";
    else {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
  }
  return out + "\"";
}

std::string number(double v) { return format_value(v).find_first_of(".e") == std::string::npos && std::isfinite(v) ? format_value(v) + ".0" : format_value(v); }

std::string distribution_toml(const Distribution& d) {
  switch (d.kind) {
    case Distribution::Kind::constant: return "{ distribution = \"constant\", value = " + number(d.a) + " }";
    case Distribution::Kind::uniform:
      return "{ distribution = \"uniform\", low = " + number(d.a) + ", high = " + number(d.b) + " }";
    case Distribution::Kind::beta:
      return "{ distribution = \"beta\", mean = " + number(d.a) + ", concentration = " + number(d.b) + " }";
    case Distribution::Kind::gamma:
      return "{ distribution = \"gamma\", mean = " + number(d.a) + ", sd = " + number(d.b) + " }";
  }
  return "";
}

}  // namespace

std::string to_toml(const Study& s, bool operational) {
  std::ostringstream o;
  const auto& t = s.model.trust;
  o << "# tava study file. Every key is optional: a missing key keeps the value of `base`.\n"
    << "base = " << quoted(s.prior == "informed" ? "exp1" : "exp2") << "\n"
    << "name = " << quoted(s.name) << "\n"
    << "description = " << quoted(s.description) << "\n"
    << "sites = " << s.sites << "                  # N, sites per mission\n\n"
    << "[model]                     # the robot's model (docs: model.md)\n"
    << "kappa = " << number(s.model.kappa) << "                 # rationality in the robot's behaviour model\n"
    << "gamma = " << number(s.model.gamma) << "                 # MDP discount\n"
    << "grid_step = " << number(s.model.grid_step) << "            # IRL grid over the health weight\n"
    << "health_cost = " << number(s.costs.health_cost) << "         # H, model units\n"
    << "time_cost = " << number(s.costs.time_cost) << "           # C, model units\n"
    << "behaviour = " << quoted(std::string(to_string(s.model.behaviour)))
    << "           # brd | reverse-psychology | disuse\n"
    << "irl_trust = " << quoted(std::string(to_string(s.model.irl_trust))) << "   # last-report | estimate\n"
    << "trust_estimation = " << quoted(std::string(to_string(t.estimation))) << "    # mle | map\n"
    << "trust_prior = " << quoted(s.trust_prior) << " # prior over theta for map: fitted to the population\n"
    << "shape_lower = " << number(t.bounds.shape_lo) << "          # bounds of alpha0, beta0\n"
    << "shape_upper = " << number(t.bounds.shape_hi) << "\n"
    << "rate_lower = " << number(t.bounds.rate_lo) << "           # bounds of v_s, v_f\n"
    << "rate_upper = " << number(t.bounds.rate_hi) << "\n"
    << "report_floor = " << number(t.report_floor) << "        # reports are clipped to [floor, ceiling]\n"
    << "report_ceiling = " << number(t.report_ceiling) << "\n"
    << "initial_v_s = " << number(t.initial_v_s) << "\n"
    << "initial_v_f = " << number(t.initial_v_f) << "\n"
    << "gradient_tolerance = " << number(t.gradient_tolerance) << "\n\n"
    << "[world]                     # what the participant experiences\n"
    << "health_loss = " << number(s.costs.health_loss) << "          # points lost to an unprotected threat\n"
    << "start_health = " << number(s.costs.start_health) << "\n"
    << "search_time_s = " << number(s.costs.search_time_s) << "\n"
    << "deploy_time_s = " << number(s.costs.deploy_time_s) << "        # extra time of the armored robot\n"
    << "time_budget_s = " << number(s.costs.time_budget_s) << "      # for the performance score\n\n"
    << "[layout]\n"
    << "threat_fraction = " << number(s.layout.threat_fraction) << "    # exactly round(fraction * N) threats\n"
    << "prior_threat = " << number(s.layout.prior_threat) << "       # the robot's prior threat level at every site\n"
    << "scan_a = " << number(s.layout.scan_a) << "                # after-scan ~ Beta(a, b), mirrored at threats\n"
    << "scan_b = " << number(s.layout.scan_b) << "\n"
    << "seeds = [";
  for (std::size_t i = 0; i < s.layout_seeds.size(); ++i) o << (i ? ", " : "") << s.layout_seeds[i];
  o << "]       # one layout per mission position, the same for every participant\n\n"
    << "[robot]\n"
    << "prior = " << quoted(s.prior) << "          # uniform | informed | a prior file (JSON)\n"
    << "strategies = [";
  for (std::size_t i = 0; i < s.strategies.size(); ++i) o << (i ? ", " : "") << quoted(std::string(to_string(s.strategies[i])));
  o << "]\n\n[design]\nlatin_square = [";
  for (std::size_t r = 0; r < s.latin_square.size(); ++r) {
    o << (r ? ", " : "") << "[";
    for (std::size_t c = 0; c < s.latin_square[r].size(); ++c) o << (c ? ", " : "") << s.latin_square[r][c];
    o << "]";
  }
  o << "]   # rows: strategy orders; participant i gets row i mod rows\n\n"
    << "[population]                # simulated participants only\n"
    << "trust_params = " << quoted(s.population.trust_params) << "   # bhat2022 (45 fitted participants) or a JSON file\n"
    << "out_of_bounds = " << quoted(s.population.out_of_bounds) << "     # clamp | reject members outside the bounds\n"
    << "health_weight = " << distribution_toml(s.population.health_weight) << "\n"
    << "kappa = " << distribution_toml(s.population.kappa) << "\n"
    << "behaviour = " << quoted(std::string(to_string(s.population.behaviour))) << "\n"
    << "preference_noise_sd = " << number(s.population.preference_noise_sd) << "\n"
    << "slider_step = " << number(s.population.slider_step) << "\n";
  const Testbed& tb = s.testbed;
  const auto list = [&](const std::vector<std::string>& items) {
    std::string text = "[\n";
    for (const auto& item : items) text += "  " + quoted(item) + ",\n";
    return text + "]";
  };
  o << "\n[testbed]                   # the browser testbed and the experiment server (tava serve)\n"
    << "completion_url = " << quoted(tb.completion_url) << "   # recruitment redirect after the last save; empty: none\n"
    << "pilot = " << (tb.pilot ? "true" : "false") << "               # every participant is a pilot (kept apart)\n";
  if (operational) {
    o << "max_participants = " << tb.max_participants
      << "     # enrolments beyond it: 503 study_full (non-pilot, not declined, not excluded)\n"
      << "fast_answer_ms = " << tb.fast_answer_ms
      << "        # flag_fast: median gap between stored answers below it (ms; 0: off)\n";
  }
  o
    << "consent_text = " << quoted(tb.consent_text) << "\n"
    << "instructions_text = " << quoted(tb.instructions_text) << "\n"
    << "debrief_text = " << quoted(tb.debrief_text) << "\n"
    << "muir_items = " << list(tb.muir_items) << "   # exactly " << kMuirItems << ", sliders 0..100\n"
    << "reliance_items = " << list(tb.reliance_items) << "   # exactly " << kRelianceItems << ", Likert 1..7\n";
  if (tb.comprehension.empty()) o << "comprehension = []\n";
  for (const auto& q : tb.comprehension) {
    o << "\n[[testbed.comprehension]]   # answered correctly before the first mission\n"
      << "id = " << quoted(q.id) << "\nquestion = " << quoted(q.question) << "\noptions = [";
    for (std::size_t i = 0; i < q.options.size(); ++i) o << (i ? ", " : "") << quoted(q.options[i]);
    o << "]\nanswer = " << quoted(q.answer) << "\n";
  }
  return o.str();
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

// The study file: reading (parse_study, load_study) and writing (to_toml), driven by the descriptors of
// params.cpp.
#include <toml++/toml.h>

#include <algorithm>
#include <sstream>

#include "distributions_toml.hpp"
#include "preregistration_toml.hpp"
#include "questionnaire_toml.hpp"
#include "task_toml.hpp"
#include "tava/core/error.hpp"
#include "tava/study/params.hpp"
#include "tava/study/prior_file.hpp"
#include "tava/study/study.hpp"
#include "toml_io.hpp"

namespace tava::study {

using toml_io::names_text;
using toml_io::number;
using toml_io::quoted;
using toml_io::TableReader;

// ---- TOML reading -------------------------------------------------------------------------------------

namespace {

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
            std::string message = "'";
            message += name.value_or("?");
            message += "' is not one of non-learner, non-adaptive-learner, adaptive-learner, aligned";
            t.fail(key, message);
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
  s.preregistration = read_preregistration(top);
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
  o += preregistration_toml(s.preregistration);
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

}  // namespace tava::study

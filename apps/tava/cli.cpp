#include "cli.hpp"

#include <charconv>
#include <cmath>
#include <iostream>
#include <thread>

#include "tava/core/error.hpp"
#include "tava/core/queries.hpp"
#include "tava/study/study.hpp"

namespace tava::cli {

double parse_number(const std::string& option, const std::string& text, double lo, double hi) {
  double value = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  auto [end, ec] = std::from_chars(first, last, value);
  const std::string range = "[" + format_value(lo) + ", " + format_value(hi) + "]";
  if (text.empty() || ec != std::errc() || end != last || !std::isfinite(value)) {
    throw InvalidInput(option + ": '" + text + "' is not a finite number; expected a number in " + range);
  }
  if (value < lo || value > hi) throw InvalidInput(option + ": " + text + " is outside " + range);
  return value;
}

long parse_integer(const std::string& option, const std::string& text, long lo, long hi) {
  long value = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    throw InvalidInput(option + ": '" + text + "' is not an integer; expected an integer in " + range);
  }
  if (value < lo || value > hi) throw InvalidInput(option + ": " + text + " is outside " + range);
  return value;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = text.find(separator, start);
    parts.push_back(text.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) return parts;
    start = at + 1;
  }
}

Shard parse_shard(const std::string& text) {
  const auto parts = split(text, '/');
  if (parts.size() != 2) throw InvalidInput("--shard: '" + text + "' is not of the form I/N (e.g. 3/10)");
  Shard s;
  s.count = static_cast<int>(parse_integer("--shard N", parts[1], 1, 1000000));
  s.index = static_cast<int>(parse_integer("--shard I", parts[0], 1, s.count));
  return s;
}

int parse_threads(const std::string& text) {
  if (text.empty()) return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(parse_integer("--threads", text, 1, 256));
}

void ModelOptions::add_to(CLI::App& app, bool with_gamma) {
  app.add_option("--kappa", kappa, "rationality in the robot's behaviour model")->capture_default_str();
  if (with_gamma) app.add_option("--gamma", gamma, "MDP discount factor, [0, 1]")->capture_default_str();
  cost_options[0] =
      app.add_option("--health-cost", health_cost, "model cost H of an unprotected threat")->capture_default_str();
  cost_options[1] =
      app.add_option("--time-cost", time_cost, "model cost C of using the armored robot")->capture_default_str();
  app.add_option("--study", study,
                 "a study file whose task (objectives, actions, costs; docs/scenarios.md) replaces the paper's "
                 "scenario and --health-cost/--time-cost");
  app.add_option("--behaviour", behaviour, "behaviour model: brd, reverse-psychology or disuse")->capture_default_str();
}

ModelConfig ModelOptions::config() const {
  ModelConfig c;
  c.kappa = parse_number("--kappa", kappa, model_range::kappa.lo, model_range::kappa.hi);
  c.gamma = parse_number("--gamma", gamma, model_range::gamma.lo, model_range::gamma.hi);
  const auto model = behaviour_model_from_string(behaviour);
  if (!model) {
    throw InvalidInput("--behaviour: '" + behaviour + "' is not one of brd, reverse-psychology, disuse");
  }
  c.behaviour = *model;
  return c;
}

Scenario ModelOptions::scenario() const {
  if (!study.empty()) {
    for (const CLI::Option* o : cost_options) {
      if (o != nullptr && o->count() > 0) {
        throw InvalidInput(o->get_name() + ": the costs are the task's of --study " + study);
      }
    }
    return study::load_study(study).scenario();
  }
  const Range cost = query_range::cost;
  return search_and_threat_with_costs(parse_number("--health-cost", health_cost, cost.lo, cost.hi),
                                      parse_number("--time-cost", time_cost, cost.lo, cost.hi));
}

nlohmann::json ModelOptions::echo() const {
  const ModelConfig c = config();
  const Scenario s = scenario();
  if (!study.empty()) {
    return {
        {"kappa", c.kappa}, {"gamma", c.gamma}, {"study", study}, {"behaviour", std::string(to_string(c.behaviour))}};
  }
  return {{"kappa", c.kappa},
          {"gamma", c.gamma},
          {"health_cost", s.model_cost(0, 1, 0)},
          {"time_cost", s.model_cost(1, 0, 1)},
          {"behaviour", std::string(to_string(c.behaviour))}};
}

void emit(bool json, const nlohmann::json& doc, const std::function<void()>& human) {
  if (json) {
    std::cout << doc.dump() << '\n';
  } else {
    human();
  }
}

void add_db_file_command(CLI::App& app, const DbFileCommand& command,
                         std::function<void(const DbFileOptions& options)> run) {
  auto opt = std::make_shared<DbFileOptions>();
  auto* cmd = app.add_subcommand(command.name, command.description);
  cmd->add_option("--db", opt->db, command.db_help)->required();
  cmd->add_option(command.file_option, opt->file, command.file_help)->required();
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt, run = std::move(run)] { run(*opt); });
}

}  // namespace tava::cli

#include "tava/study/task.hpp"

#include <cmath>
#include <set>

#include "task_toml.hpp"
#include "tava/core/error.hpp"

namespace tava::study {

namespace {

bool is_id(const std::string& id) {
  if (id.empty() || id.size() > 40 || !(id[0] >= 'a' && id[0] <= 'z')) return false;
  for (char c : id) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

void check_id(const std::string& where, const std::string& id, std::set<std::string>& seen) {
  if (!is_id(id)) {
    throw InvalidInput(where + ".id: '" + id + "' must be 1 to 40 of a-z, 0-9, _ starting with a letter");
  }
  if (!seen.insert(id).second) throw InvalidInput(where + ".id: '" + id + "' appears twice");
}

void check_table(const std::string& where, const std::vector<std::vector<double>>& table, int n) {
  if (table.size() != 2) {
    throw InvalidInput(where + ": needs 2 rows (no threat, threat), has " + std::to_string(table.size()));
  }
  for (std::size_t d = 0; d < 2; ++d) {
    if (static_cast<int>(table[d].size()) != n) {
      throw InvalidInput(where + ": row " + std::to_string(d + 1) + " has " + std::to_string(table[d].size()) +
                         " costs, needs one per action (" + std::to_string(n) + ")");
    }
    for (double c : table[d]) {
      if (!std::isfinite(c) || c < 0.0 || c > 1e9) {
        throw InvalidInput(where + ": " + format_value(c) + " is not a cost in [0, 1e9]");
      }
    }
  }
}

}  // namespace

std::vector<std::string> Task::objective_ids() const {
  std::vector<std::string> ids;
  for (const auto& o : objectives) ids.push_back(o.id);
  return ids;
}

void Task::validate() const {
  if (objectives.size() < 2) {
    throw InvalidInput("objective: needs at least 2 [[objective]] tables (weights trade objectives off), has " +
                       std::to_string(objectives.size()));
  }
  if (actions.size() < 2) {
    throw InvalidInput("action: needs at least 2 [[action]] tables, has " + std::to_string(actions.size()));
  }
  const int n = num_actions();
  std::set<std::string> ids;
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const ActionSpec& a = actions[i];
    const std::string where = "action[" + std::to_string(i + 1) + "]";
    check_id(where, a.id, ids);
    if (a.label.empty()) throw InvalidInput("action." + a.id + ".label: must not be empty");
    require_in_range("action." + a.id + ".wait_s", a.wait_s, 0.0, 120.0);
  }
  ids.clear();
  for (std::size_t i = 0; i < objectives.size(); ++i) {
    const ObjectiveSpec& o = objectives[i];
    check_id("objective[" + std::to_string(i + 1) + "]", o.id, ids);
    const std::string where = "objective." + o.id;
    if (o.label.empty()) throw InvalidInput(where + ".label: must not be empty");
    require_in_range(where + ".budget", o.budget, 1e-9, 1e9);
    if (o.display != "bar" && o.display != "clock") {
      throw InvalidInput(where + ".display: '" + o.display + "' is not one of bar, clock");
    }
    check_table(where + ".model_cost", o.model_cost, n);
    check_table(where + ".world_cost", o.world_cost, n);
  }
  // An action whose model cost is at most every other's on every objective and outcome is best for every weight:
  // the human's choices would say nothing about the weights.
  for (int a = 0; a < n; ++a) {
    bool dominates = true;
    for (const auto& o : objectives)
      for (int d = 0; d < 2; ++d)
        for (int b = 0; b < n; ++b) dominates = dominates && o.model_cost[d][a] <= o.model_cost[d][b];
    if (dominates) {
      throw InvalidInput("objective.*.model_cost: the action '" + actions[a].id +
                         "' costs no more than every other action on every objective and outcome, so it is best for "
                         "every weight and nothing can be learned; make it cost more on some objective");
    }
  }
}

Scenario Task::scenario() const {
  std::vector<std::string> names;
  for (const auto& a : actions) names.push_back(a.id);
  std::vector<Objective> list;
  for (const auto& o : objectives) list.push_back({o.id, o.unit, o.budget, o.model_cost, o.world_cost, o.floored});
  return Scenario("study", std::move(names), std::move(list));
}

Task paper_task(const SearchThreatCosts& c, double search_wait_s, double deploy_wait_s) {
  const Scenario s = search_and_threat(c);
  Task t;
  const char* labels[] = {"Health", "Time"};
  for (int k = 0; k < 2; ++k) {
    const Objective& o = s.objectives()[k];
    t.objectives.push_back(
        {o.name, labels[k], o.unit, o.budget, o.floored, k == 0 ? "bar" : "clock", o.model_cost, o.world_cost});
  }
  t.actions = {{"alone", "Go in alone", "Searching the site", search_wait_s},
               {"armored_robot", "Use the armored robot", "The armored robot deploys, then the search",
                deploy_wait_s + search_wait_s}};
  return t;
}

// ---- TOML ---------------------------------------------------------------------------------------------

namespace {

std::vector<std::vector<double>> read_table(toml_io::TableReader& t, const std::string& key) {
  const toml::array* rows = t.array(key);
  if (rows == nullptr) t.fail(key, "is required: [[no-threat cost per action], [threat cost per action]]");
  std::vector<std::vector<double>> out;
  for (const auto& row : *rows) {
    if (!row.is_array()) t.fail(key, "must be a list of 2 lists of numbers (no threat, threat)");
    std::vector<double> costs;
    for (const auto& v : *row.as_array()) {
      if (!v.is_number()) t.fail(key, "must be a list of 2 lists of numbers (no threat, threat)");
      costs.push_back(v.value<double>().value());
    }
    out.push_back(std::move(costs));
  }
  return out;
}

std::string table_text(const std::vector<std::vector<double>>& table) {
  std::string o = "[";
  for (std::size_t d = 0; d < table.size(); ++d) {
    o += d ? ", [" : "[";
    for (std::size_t a = 0; a < table[d].size(); ++a) o += (a ? ", " : "") + toml_io::number(table[d][a]);
    o += "]";
  }
  return o + "]";
}

template <class F>
void each_table(toml_io::TableReader& top, const std::string& key, F&& read) {
  const toml::array* tables = top.array(key);
  if (tables == nullptr) return;
  for (std::size_t i = 0; i < tables->size(); ++i) {
    const toml::node& node = *tables->get(i);
    if (!node.is_table()) top.fail(key, "must be a list of tables ([[" + key + "]])");
    toml_io::TableReader t(node.as_table(), key + "[" + std::to_string(i + 1) + "]", top.source());
    read(t);
    t.finish();
  }
}

}  // namespace

std::optional<Task> read_task(toml_io::TableReader& top) {
  Task task;
  bool any_objective = false, any_action = false;
  each_table(top, "objective", [&](toml_io::TableReader& t) {
    any_objective = true;
    ObjectiveSpec o;
    o.id = t.string("id", "");
    o.label = t.string("label", o.id);
    o.unit = t.string("unit", "");
    o.budget = t.number("budget", o.budget, 1e-9, 1e9);
    o.floored = t.boolean("floored", o.floored);
    o.display = t.string("display", o.display);
    o.model_cost = read_table(t, "model_cost");
    o.world_cost = read_table(t, "world_cost");
    task.objectives.push_back(std::move(o));
  });
  each_table(top, "action", [&](toml_io::TableReader& t) {
    any_action = true;
    ActionSpec a;
    a.id = t.string("id", "");
    a.label = t.string("label", a.id);
    a.description = t.string("description", "");
    a.wait_s = t.number("wait_s", a.wait_s, 0.0, 120.0);
    task.actions.push_back(std::move(a));
  });
  if (!any_objective && !any_action) return std::nullopt;
  if (!any_action) top.fail("action", "a study with [[objective]] tables needs [[action]] tables too");
  if (!any_objective) top.fail("objective", "a study with [[action]] tables needs [[objective]] tables too");
  return task;
}

std::string task_toml(const Task& task) {
  using toml_io::number;
  using toml_io::quoted;
  std::string o =
      "\n# The task (docs/scenarios.md): actions in order (ids 0..n-1 in the data); each objective's costs are\n"
      "# [[no threat, per action], [threat, per action]]: model_cost in the agent's units, world_cost in `unit`.\n";
  for (const auto& a : task.actions) {
    o += "\n[[action]]\nid = " + quoted(a.id) + "\nlabel = " + quoted(a.label) +
         "\ndescription = " + quoted(a.description) + "\nwait_s = " + number(a.wait_s) + "\n";
  }
  for (const auto& ob : task.objectives) {
    o += "\n[[objective]]\nid = " + quoted(ob.id) + "\nlabel = " + quoted(ob.label) + "\nunit = " + quoted(ob.unit) +
         "\nbudget = " + number(ob.budget) + "\nfloored = " + (ob.floored ? "true" : "false") +
         "\ndisplay = " + quoted(ob.display) + "\nmodel_cost = " + table_text(ob.model_cost) +
         "\nworld_cost = " + table_text(ob.world_cost) + "\n";
  }
  return o;
}

}  // namespace tava::study

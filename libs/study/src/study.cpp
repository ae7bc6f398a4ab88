// A study: its validation (the rules about several keys together), the testbed's texts and the presets.
// The parameters are params.cpp, the study file study_toml.cpp, the distributions distributions.cpp, the
// trust population population.cpp.
#include "tava/study/study.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "distributions_toml.hpp"
#include "tava/core/error.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/measures.hpp"
#include "tava/study/params.hpp"

namespace tava::study {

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
    std::string where = "questionnaire.";
    if (q.id.empty()) {
      where += '[';
      where += std::to_string(i + 1);
      where += ']';
    } else {
      where += q.id;
    }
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

std::string Testbed::completion_link(const std::string& code) const {
  std::string out = completion_url;
  const std::string mark = "{completion_code}";
  for (auto at = out.find(mark); at != std::string::npos; at = out.find(mark, at + code.size()))
    out.replace(at, mark.size(), code);
  return out;
}

Testbed::Testbed()
    : consent_text(
          "You are invited to take part in a study on how people work with a recommender agent. You will play three "
          "short search missions in your browser (about 50 minutes). Taking part is voluntary; you may stop at any "
          "time. We store your answers and choices under a random id, without your name."),
      instructions_text(
          "You search the sites of a town for threats. Before each site a drone scans it and reports the chance of a "
          "threat. An agent recommends whether to use the armored robot: it protects you from a threat (no health "
          "lost) but makes the search slower. Going in alone is faster, but you lose health if a threat is there. "
          "After every site, tell us how much you trust the agent's recommendations with the trust slider."),
      debrief_text(
          "Thank you! The study compares agents that learn what you care about (health or time) with agents that "
          "do not. You may now close this page."),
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

}  // namespace tava::study

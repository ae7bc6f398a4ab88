#include "tava/study/prior_file.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tava/core/error.hpp"

namespace tava::study {

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path + ": cannot be read (no such file, or no permission)");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

WeightBelief prior_from_json(const nlohmann::json& doc, const Scenario& scenario,
                             std::shared_ptr<const WeightGrid> grid, const std::string& source) {
  const auto fail = [&](const std::string& what) { throw InvalidInput(source + ": " + what); };
  if (!doc.is_object()) fail("a prior file must hold a JSON object");
  if (!doc.contains("format") || !doc["format"].is_string() || doc["format"].get<std::string>() != "tava-prior/1") {
    fail("\"format\" must be \"tava-prior/1\"");
  }
  if (doc.contains("objectives")) {
    const auto& names = doc["objectives"];
    if (!names.is_array() || static_cast<int>(names.size()) != scenario.num_objectives()) {
      fail("\"objectives\" must list the scenario's " + std::to_string(scenario.num_objectives()) + " objectives");
    }
    for (int k = 0; k < scenario.num_objectives(); ++k) {
      if (!names[k].is_string() || names[k].get<std::string>() != scenario.objectives()[k].name) {
        fail("objective " + std::to_string(k) + " is " + names[k].dump() + ", the scenario's is \"" +
             scenario.objectives()[k].name + "\"");
      }
    }
  }
  if (!doc.contains("grid") || !doc["grid"].is_array()) fail("needs \"grid\", a list of weight vectors");
  if (!doc.contains("probabilities") || !doc["probabilities"].is_array()) fail("needs \"probabilities\", a list");
  const auto& points = doc["grid"];
  const auto& probs = doc["probabilities"];
  if (points.size() != probs.size()) {
    fail("\"grid\" has " + std::to_string(points.size()) + " points but \"probabilities\" " +
         std::to_string(probs.size()) + " values");
  }
  if (points.size() != grid->size()) {
    fail("has " + std::to_string(points.size()) + " grid points; the model's grid (step " + format_value(grid->step()) +
         ") has " + std::to_string(grid->size()));
  }
  std::vector<double> values(grid->size(), -1.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& point = points[i];
    if (!point.is_array() || static_cast<int>(point.size()) != grid->num_objectives()) {
      fail("grid point " + std::to_string(i) + " must be a list of " + std::to_string(grid->num_objectives()) +
           " weights");
    }
    Weights w;
    for (const auto& x : point) {
      if (!x.is_number()) fail("grid point " + std::to_string(i) + " has a non-number " + x.dump());
      w.push_back(x.get<double>());
    }
    const std::size_t index = grid->find(w);
    if (index == grid->size())
      fail("grid point " + std::to_string(i) + " " + point.dump() + " is not on the model's grid");
    if (values[index] >= 0.0) fail("grid point " + std::to_string(i) + " " + point.dump() + " appears twice");
    if (!probs[i].is_number()) fail("probability " + std::to_string(i) + " is " + probs[i].dump() + ", not a number");
    values[index] = probs[i].get<double>();
  }
  return WeightBelief::from_values(std::move(grid), std::move(values));
}

nlohmann::json prior_to_json(const WeightBelief& belief, const Scenario& scenario, const std::string& description) {
  nlohmann::json doc;
  doc["format"] = "tava-prior/1";
  doc["description"] = description;
  nlohmann::json names = nlohmann::json::array();
  for (const auto& o : scenario.objectives()) names.push_back(o.name);
  doc["objectives"] = names;
  doc["step"] = belief.grid().step();
  nlohmann::json grid = nlohmann::json::array();
  for (std::size_t i = 0; i < belief.grid().size(); ++i) {
    const auto p = belief.grid().point(i);
    grid.push_back(std::vector<double>(p.begin(), p.end()));
  }
  doc["grid"] = grid;
  doc["probabilities"] = std::vector<double>(belief.probabilities().begin(), belief.probabilities().end());
  doc["mean"] = belief.mean();
  return doc;
}

WeightBelief make_prior(const std::string& spec, const Scenario& scenario, std::shared_ptr<const WeightGrid> grid) {
  if (spec == "uniform") return WeightBelief::uniform(std::move(grid));
  if (spec == "informed") {
    if (grid->num_objectives() != 2) {
      throw InvalidInput("prior 'informed': defined for two objectives; give a prior file for " +
                         std::to_string(grid->num_objectives()));
    }
    return WeightBelief::dirichlet(std::move(grid), kInformedPriorConcentration);
  }
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(read_text_file(spec));
  } catch (const nlohmann::json::parse_error& e) {
    throw InvalidInput(spec + ": not valid JSON (" + e.what() + ")");
  }
  return prior_from_json(doc, scenario, std::move(grid), spec);
}

}  // namespace tava::study

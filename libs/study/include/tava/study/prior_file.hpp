// Prior files over the weight simplex (JSON), and named priors. The only place that reads or writes them.
//
//   {"format": "tava-prior/1", "objectives": ["health", "time"], "step": 0.05,
//    "grid": [[0, 1], [0.05, 0.95], …], "probabilities": [ … ], "description": "…"}
#pragma once

#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "tava/core/irl.hpp"
#include "tava/core/scenario.hpp"

namespace tava::study {

// "uniform", "informed" (the project's default informed prior, see kInformedPriorConcentration; two
// objectives only) or the path of a prior file. Throws InvalidInput naming the spec, the file and the field.
WeightBelief make_prior(const std::string& spec, const Scenario& scenario, std::shared_ptr<const WeightGrid> grid);

// Parses a prior document; `source` names it in error messages.
WeightBelief prior_from_json(const nlohmann::json& doc, const Scenario& scenario,
                             std::shared_ptr<const WeightGrid> grid, const std::string& source);
nlohmann::json prior_to_json(const WeightBelief& belief, const Scenario& scenario, const std::string& description);

// Reads a whole text file; throws InvalidInput naming the path when it cannot be read.
std::string read_text_file(const std::string& path);

}  // namespace tava::study

// The trust population of the simulated participants: Bhat et al.'s 2022 fitted parameters or a JSON file.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "embedded_data.hpp"
#include "tava/core/error.hpp"
#include "tava/study/prior_file.hpp"
#include "tava/study/study.hpp"

namespace tava::study {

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

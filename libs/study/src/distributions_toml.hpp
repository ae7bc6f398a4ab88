// The TOML form of a distribution table, { distribution = "beta", mean = 0.8, concentration = 10 }: shared by
// the study file's reader, writer and validation (distributions.cpp).
#pragma once

#include <string>
#include <string_view>

#include "tava/study/study.hpp"
#include "toml_io.hpp"

namespace tava::study {

std::string_view distribution_kind_name(Distribution::Kind kind);
std::string distribution_toml(const Distribution& d);
// The table `key` of `parent` (`fallback` when absent); a bad kind or sub-key fails naming it.
Distribution read_distribution(toml_io::TableReader& parent, const std::string& key, const Distribution& fallback);

}  // namespace tava::study

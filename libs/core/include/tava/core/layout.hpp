// Mission layouts (model.md §1): a pure function of a seed, so every participant can see the same layouts.
#pragma once

#include <cstdint>
#include <vector>

#include "tava/core/error.hpp"

namespace tava {

// The accepted ranges of LayoutOptions (the one source for validate() and the study file's [layout] keys).
namespace layout_range {
inline constexpr Range threat_fraction{0.0, 1.0};
inline constexpr Range prior_threat{0.0, 1.0};
inline constexpr Range scan{1e-3, 1e6};  // the after-scan Beta's a and b
// N, sites per mission: 1 … kMaxSites everywhere (layouts, study files, agents, the CLI).
inline constexpr int kMaxSites = 10000;
}  // namespace layout_range

struct LayoutOptions {
  int sites = 40;                  // N ≥ 1
  double threat_fraction = 0.575;  // exactly round(fraction·N) threat sites, placed at random
  double prior_threat = 0.575;     // d_i at every site (the robot's prior knowledge)
  double scan_a = 4.0;             // after-scan s ~ Beta(a, b) without a threat, 1 − Beta(a, b) with one
  double scan_b = 28.0;
  void validate() const;  // throws InvalidInput naming the field
};

struct MissionLayout {
  std::uint64_t seed = 0;
  std::vector<double> prior_threat;  // d_i, i = 0 … N−1
  std::vector<double> after_scan;    // s_i, the drone's reported threat level
  std::vector<int> threat;           // D_i ∈ {0, 1}, the truth (never given to the robot before the choice)
  [[nodiscard]] int sites() const { return static_cast<int>(threat.size()); }
};

MissionLayout generate_layout(std::uint64_t seed, const LayoutOptions& options = {});

}  // namespace tava

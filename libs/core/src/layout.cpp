#include "tava/core/layout.hpp"

#include <cmath>
#include <numeric>

#include "tava/core/error.hpp"
#include "tava/core/rng.hpp"

namespace tava {

void LayoutOptions::validate() const {
  if (sites < 1 || sites > layout_range::kMaxSites) {
    throw InvalidInput("sites: " + std::to_string(sites) + " is outside [1, " +
                       std::to_string(layout_range::kMaxSites) + "]");
  }
  require_in_range("threat fraction", threat_fraction, layout_range::threat_fraction);
  require_in_range("prior threat", prior_threat, layout_range::prior_threat);
  require_in_range("scan Beta a", scan_a, layout_range::scan);
  require_in_range("scan Beta b", scan_b, layout_range::scan);
}

MissionLayout generate_layout(std::uint64_t seed, const LayoutOptions& options) {
  options.validate();
  const int n = options.sites;
  Rng rng = Rng::derive(seed, {0x6c61796f7574ULL});  // "layout"
  MissionLayout layout;
  layout.seed = seed;
  layout.prior_threat.assign(n, options.prior_threat);
  layout.threat.assign(n, 0);
  layout.after_scan.resize(n);

  // round(fraction·N), halves up; the 1e-9 keeps 0.575·100 = 57.4999… (binary rounding) at 58.
  const auto threats = static_cast<int>(std::floor(options.threat_fraction * n + 0.5 + 1e-9));
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  for (int i = 0; i < threats; ++i) {  // partial Fisher-Yates: the first `threats` entries are the threat sites
    const auto j = i + static_cast<int>(rng.below(static_cast<std::uint64_t>(n - i)));
    std::swap(order[i], order[j]);
    layout.threat[order[i]] = 1;
  }
  for (int i = 0; i < n; ++i) {
    const double x = rng.beta(options.scan_a, options.scan_b);
    layout.after_scan[i] = layout.threat[i] ? 1.0 - x : x;
  }
  return layout;
}

}  // namespace tava

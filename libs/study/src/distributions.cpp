// The population's distributions (docs/population.md): drawing, their kinds' sub-keys and ranges, and their
// TOML form (one descriptor table, kDistributionKinds, for reading, writing and validation).
#include <array>
#include <stdexcept>

#include "distributions_toml.hpp"
#include "tava/core/error.hpp"
#include "tava/study/study.hpp"

namespace tava::study {

using toml_io::number;

// ---- distributions -----------------------------------------------------------------------------------

double Distribution::sample(Rng& rng) const {
  switch (kind) {
    case Kind::constant:
      return a;
    case Kind::uniform:
      return a + (b - a) * rng.uniform();
    case Kind::beta:
      return rng.beta(a * b, (1.0 - a) * b);
    case Kind::gamma: {
      const double shape = (a / b) * (a / b);
      return rng.gamma(shape) * (a / shape);
    }
  }
  return a;
}

double Distribution::mean() const {
  return kind == Kind::uniform ? 0.5 * (a + b) : a;
}

Weights WeightsDistribution::sample(Rng& rng) const {
  if (mean.size() == 2) {  // the Beta of the first weight
    const double w = rng.beta(mean[0] * concentration, mean[1] * concentration);
    return {w, 1.0 - w};
  }
  Weights w(mean.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < mean.size(); ++k) sum += w[k] = rng.gamma(mean[k] * concentration);
  for (double& x : w) x /= sum;
  return w;
}

// Each kind's name and its two parameters (a, b): TOML sub-key, accepted range, default. The one source for
// reading, writing (to_toml) and validate(); constant has one parameter.
namespace {
struct KindParam {
  const char* key;
  Range range;
  double fallback;
};
struct DistributionKind {
  Distribution::Kind kind;
  const char* name;
  KindParam a, b;
};
constexpr std::array<DistributionKind, 4> kDistributionKinds{{
    {Distribution::Kind::constant, "constant", {"value", {-1e9, 1e9}, 0.0}, {nullptr, {0.0, 0.0}, 0.0}},
    {Distribution::Kind::uniform, "uniform", {"low", {-1e9, 1e9}, 0.0}, {"high", {-1e9, 1e9}, 1.0}},
    {Distribution::Kind::beta, "beta", {"mean", {1e-6, 1.0 - 1e-6}, 0.5}, {"concentration", {1e-3, 1e6}, 2.0}},
    {Distribution::Kind::gamma, "gamma", {"mean", {1e-9, 1e9}, 1.0}, {"sd", {1e-9, 1e9}, 1.0}},
}};

const DistributionKind& kind_of(Distribution::Kind kind) {
  for (const auto& k : kDistributionKinds)
    if (k.kind == kind) return k;
  throw std::logic_error("distribution kind without a descriptor");
}
}  // namespace

void Distribution::validate(const std::string& what) const {
  const DistributionKind& k = kind_of(kind);
  require_in_range(what + "." + k.a.key, a, k.a.range);
  if (k.b.key != nullptr) require_in_range(what + "." + k.b.key, b, k.b.range);
  if (kind == Kind::uniform) require_in_range(what + ".high", b, a, k.b.range.hi);
}

std::string_view distribution_kind_name(Distribution::Kind kind) {
  return kind_of(kind).name;
}

std::string distribution_toml(const Distribution& d) {
  const DistributionKind& k = kind_of(d.kind);
  std::string text = std::string("{ distribution = \"") + k.name + "\", " + k.a.key + " = " + number(d.a);
  if (k.b.key != nullptr) text += std::string(", ") + k.b.key + " = " + number(d.b);
  return text + " }";
}

Distribution read_distribution(toml_io::TableReader& parent, const std::string& key, const Distribution& fallback) {
  toml_io::TableReader t = parent.table(key);
  if (!t.present()) return fallback;
  const std::string kind = t.string("distribution", "");
  const DistributionKind* k = nullptr;
  std::string names;
  for (const auto& candidate : kDistributionKinds) {
    if (kind == candidate.name) k = &candidate;
    names += (names.empty() ? "" : ", ") + std::string(candidate.name);
  }
  if (k == nullptr) t.fail("distribution", "'" + kind + "' is not one of " + names);
  Distribution d{k->kind, t.number(k->a.key, k->a.fallback, k->a.range.lo, k->a.range.hi), 0.0};
  if (k->b.key != nullptr) d.b = t.number(k->b.key, k->b.fallback, k->b.range.lo, k->b.range.hi);
  t.finish();
  return d;
}

}  // namespace tava::study

#include "tava/core/trust.hpp"

#include <nlopt.h>

#include <algorithm>
#include <boost/math/special_functions/digamma.hpp>
#include <cmath>
#include <cstring>

#include "tava/core/error.hpp"

namespace tava {

namespace {

using no_promotion = boost::math::policies::policy<boost::math::policies::promote_double<false>>;

inline double digamma(double x) {
  return boost::math::digamma(x, no_promotion());
}
inline double log_gamma(double x) {
  int sign;
  return lgamma_r(x, &sign);
}

// Two independent 64-bit lanes over the bits of each value (splitmix64's finaliser after an add).
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
void absorb(TrustFitCache::Key& key, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  key[0] = mix(key[0] + bits + 0x9E3779B97F4A7C15ULL);
  key[1] = mix((key[1] ^ bits) * 0xD6E8FEB86659FD93ULL + 0x632BE59BD9B4E019ULL);
}

std::array<double, 4> as_array(const TrustParams& t) {
  return {t.alpha0, t.beta0, t.v_s, t.v_f};
}
TrustParams from_array(const double* x) {
  return {x[0], x[1], x[2], x[3]};
}

}  // namespace

BetaShape trust_distribution(const TrustParams& theta, int successes, int failures) {
  return {theta.alpha0 + theta.v_s * successes, theta.beta0 + theta.v_f * failures};
}

double expected_trust(const TrustParams& theta, int successes, int failures) {
  return trust_distribution(theta, successes, failures).mean();
}

double TrustPrior::log_density(const TrustParams& theta) const {
  const auto x = as_array(theta);
  double lp = 0.0;
  for (int k = 0; k < 4; ++k) lp += (shape[k] - 1.0) * std::log(x[k]) - rate[k] * x[k];
  return lp;
}

TrustPrior fit_population_prior(std::span<const TrustParams> population, const TrustBounds& bounds) {
  if (population.size() < 2) {
    throw InvalidInput("trust prior: needs at least 2 members in the population, got " +
                       std::to_string(population.size()));
  }
  const auto lo = bounds.lower(), hi = bounds.upper();
  TrustPrior prior;
  for (int k = 0; k < 4; ++k) {
    double mean = 0.0, sq = 0.0;
    for (const auto& member : population) mean += std::clamp(as_array(member)[k], lo[k], hi[k]);
    mean /= static_cast<double>(population.size());
    for (const auto& member : population) {
      const double d = std::clamp(as_array(member)[k], lo[k], hi[k]) - mean;
      sq += d * d;
    }
    const double variance = sq / static_cast<double>(population.size() - 1);
    const double shape = variance > 0 ? std::max(1.0, mean * mean / variance) : 1.0;
    prior.shape[k] = shape;
    prior.rate[k] = shape / mean;
  }
  return prior;
}

std::string_view to_string(TrustEstimation estimation) {
  return estimation == TrustEstimation::maximum_likelihood ? "mle" : "map";
}

TrustEstimator::TrustEstimator(TrustFitOptions options) : options_(std::move(options)) {
  const auto& b = options_.bounds;
  if (!(b.shape_lo > 0 && b.shape_lo < b.shape_hi && b.rate_lo > 0 && b.rate_lo < b.rate_hi)) {
    throw InvalidInput("trust bounds: need 0 < lower < upper for both the shapes and the rates");
  }
  if (!(options_.report_floor > 0 && options_.report_floor < options_.report_ceiling && options_.report_ceiling < 1)) {
    throw InvalidInput("trust report clipping: need 0 < floor < ceiling < 1, got [" +
                       format_value(options_.report_floor) + ", " + format_value(options_.report_ceiling) + "]");
  }
  reports_.reserve(64);
  const auto& o = options_;
  for (double v :
       {b.shape_lo, b.shape_hi, b.rate_lo, b.rate_hi, o.report_floor, o.report_ceiling, o.initial_v_s, o.initial_v_f,
        o.gradient_tolerance, static_cast<double>(o.max_evaluations), static_cast<double>(o.estimation)})
    absorb(digest_, v);
  for (int k = 0; k < 4; ++k) absorb(digest_, o.prior.shape[k]), absorb(digest_, o.prior.rate[k]);
}

TrustFitCache::TrustFitCache(std::size_t capacity)
    : capacity_(std::max<std::size_t>(capacity / kShards, 1)), shards_(std::make_unique<Shard[]>(kShards)) {}

std::optional<TrustFit> TrustFitCache::find(const Key& key) const {
  Shard& shard = shards_[key[1] % kShards];
  std::lock_guard lock(shard.mutex);
  const auto it = shard.fits.find(key);
  if (it == shard.fits.end()) return std::nullopt;
  ++shard.hits;
  return it->second;
}

void TrustFitCache::insert(const Key& key, const TrustFit& fit) {
  Shard& shard = shards_[key[1] % kShards];
  std::lock_guard lock(shard.mutex);
  if (shard.fits.size() >= capacity_) shard.fits.clear();
  shard.fits.emplace(key, fit);
}

std::size_t TrustFitCache::hits() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < kShards; ++i) {
    std::lock_guard lock(shards_[i].mutex);
    n += shards_[i].hits;
  }
  return n;
}

std::size_t TrustFitCache::size() const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < kShards; ++i) {
    std::lock_guard lock(shards_[i].mutex);
    n += shards_[i].fits.size();
  }
  return n;
}

double TrustEstimator::clip(double report) const {
  return std::clamp(report, options_.report_floor, options_.report_ceiling);
}

void TrustEstimator::add_report(int successes, int failures, double report) {
  require_in_range("trust report", report, 0.0, 1.0);
  const double t = clip(report);
  reports_.push_back({static_cast<double>(successes), static_cast<double>(failures), std::log(t), std::log1p(-t)});
  for (double v : {reports_.back().successes, reports_.back().failures, reports_.back().log_t, reports_.back().log_1mt})
    absorb(digest_, v);
}

TrustParams TrustEstimator::initial_guess(double initial_report) const {
  const double t0 = clip(initial_report);
  const auto lo = options_.bounds.lower(), hi = options_.bounds.upper();
  return {std::clamp(100.0 * t0, lo[0], hi[0]), std::clamp(100.0 * (1.0 - t0), lo[1], hi[1]),
          std::clamp(options_.initial_v_s, lo[2], hi[2]), std::clamp(options_.initial_v_f, lo[3], hi[3])};
}

double TrustEstimator::log_likelihood(const TrustParams& theta, std::span<double> gradient) const {
  double ll = 0.0;
  double g[4] = {0, 0, 0, 0};
  for (const Report& r : reports_) {
    const double a = theta.alpha0 + theta.v_s * r.successes;
    const double b = theta.beta0 + theta.v_f * r.failures;
    ll += log_gamma(a + b) - log_gamma(a) - log_gamma(b) + (a - 1.0) * r.log_t + (b - 1.0) * r.log_1mt;
    if (!gradient.empty()) {
      const double psi_ab = digamma(a + b);
      const double da = psi_ab - digamma(a) + r.log_t;    // A_j
      const double db = psi_ab - digamma(b) + r.log_1mt;  // B_j
      g[0] += da;
      g[1] += db;
      g[2] += r.successes * da;
      g[3] += r.failures * db;
    }
  }
  if (!gradient.empty()) std::copy(g, g + 4, gradient.begin());
  return ll;
}

double TrustEstimator::objective(const TrustParams& theta, std::span<double> gradient) const {
  double value = log_likelihood(theta, gradient);
  if (options_.estimation == TrustEstimation::maximum_a_posteriori) {
    value += options_.prior.log_density(theta);
    if (!gradient.empty()) {
      const auto x = as_array(theta);
      for (int k = 0; k < 4; ++k) gradient[k] += (options_.prior.shape[k] - 1.0) / x[k] - options_.prior.rate[k];
    }
  }
  return value;
}

namespace {

// Norm of the gradient with the components that push out of the box removed (maximization).
double projected_norm(const double* x, const double* g, const std::array<double, 4>& lo,
                      const std::array<double, 4>& hi) {
  double sq = 0.0;
  for (int k = 0; k < 4; ++k) {
    const bool at_lo = x[k] <= lo[k] * (1.0 + 1e-14);
    const bool at_hi = x[k] >= hi[k] * (1.0 - 1e-14);
    if ((at_lo && g[k] < 0) || (at_hi && g[k] > 0)) continue;
    sq += g[k] * g[k];
  }
  return std::sqrt(sq);
}

struct FitState {
  const TrustEstimator* estimator;
  nlopt_opt opt;
  std::array<double, 4> lo, hi;
  double tolerance;
  int evaluations = 0;
  bool converged = false;
  double best_value = -HUGE_VAL;
  double best_pg = HUGE_VAL;
  double best_x[4] = {0, 0, 0, 0};
};

double nlopt_objective(unsigned, const double* x, double* grad, void* data) {
  auto& s = *static_cast<FitState*>(data);
  ++s.evaluations;
  double g[4];
  const double value = s.estimator->objective(from_array(x), std::span<double>(g, 4));
  if (grad != nullptr) std::copy(g, g + 4, grad);
  const double pg = projected_norm(x, g, s.lo, s.hi);
  if (value > s.best_value || (value == s.best_value && pg < s.best_pg)) {
    s.best_value = value;
    s.best_pg = pg;
    std::copy(x, x + 4, s.best_x);
  }
  if (pg < s.tolerance) {
    s.converged = true;
    s.best_value = value;
    s.best_pg = pg;
    std::copy(x, x + 4, s.best_x);
    nlopt_force_stop(s.opt);
  }
  return value;
}

}  // namespace

double TrustEstimator::projected_gradient_norm(const TrustParams& theta) const {
  double g[4];
  (void)objective(theta, std::span<double>(g, 4));
  const auto x = as_array(theta);
  return projected_norm(x.data(), g, options_.bounds.lower(), options_.bounds.upper());
}

TrustFit TrustEstimator::fit(const TrustParams& start) {
  if (reports_.empty()) throw StateError("trust fit: no reports to fit");
  if (!cache_) return fit_uncached(start);
  TrustFitCache::Key key = digest_;
  for (double v : as_array(start)) absorb(key, v);
  if (auto hit = cache_->find(key)) return *hit;
  TrustFit result = fit_uncached(start);
  cache_->insert(key, result);
  return result;
}

TrustFit TrustEstimator::fit_uncached(const TrustParams& start) {
  FitState state{this,
                 nullptr,
                 options_.bounds.lower(),
                 options_.bounds.upper(),
                 options_.gradient_tolerance,
                 0,
                 false,
                 -HUGE_VAL,
                 HUGE_VAL,
                 {0, 0, 0, 0}};
  std::array<double, 4> x = as_array(start);
  for (int k = 0; k < 4; ++k) x[k] = std::clamp(x[k], state.lo[k], state.hi[k]);

  // The objective is concave in θ (a Beta log-likelihood is concave in (α, β), and α_j, β_j are linear in
  // θ), so a point with a vanishing projected gradient is the bounded maximum. L-BFGS runs until that
  // holds; restarts drop a stale curvature memory when the optimizer stops early on round-off.
  //
  // NLopt's L-BFGS keeps (and zeroes at every start) one correction pair per allowed evaluation by default. A run
  // with storage for kMemory pairs takes the same steps as long as it makes fewer iterations than that (each
  // iteration costs at least one evaluation), so a run that used kMemory − 2 evaluations or more is repeated
  // with the default storage: the fit is the same either way, without the default's cost.
  constexpr int kMemory = 64;
  const auto run = [&](int storage) {
    nlopt_opt opt = nlopt_create(NLOPT_LD_LBFGS, 4);
    state.opt = opt;
    nlopt_set_lower_bounds(opt, state.lo.data());
    nlopt_set_upper_bounds(opt, state.hi.data());
    nlopt_set_max_objective(opt, nlopt_objective, &state);
    nlopt_set_maxeval(opt, options_.max_evaluations - state.evaluations);
    if (storage > 0) nlopt_set_vector_storage(opt, static_cast<unsigned>(storage));
    nlopt_set_ftol_rel(opt, 1e-15);
    nlopt_set_xtol_rel(opt, 1e-15);
    double value = 0.0;
    nlopt_optimize(opt, x.data(), &value);
    nlopt_destroy(opt);
  };
  for (int restart = 0; restart < 8 && !state.converged && state.evaluations < options_.max_evaluations; ++restart) {
    const FitState before = state;
    const std::array<double, 4> from = x;
    const int budget = options_.max_evaluations - state.evaluations;
    run(std::min(kMemory, budget));
    if (budget > kMemory && state.evaluations - before.evaluations >= kMemory - 2) {
      state = before;
      x = from;
      run(0);
    }
    std::copy(state.best_x, state.best_x + 4, x.begin());
  }

  TrustFit result;
  result.theta = from_array(state.best_x);
  result.log_likelihood = log_likelihood(result.theta);
  result.log_posterior = objective(result.theta);
  result.projected_gradient_norm = state.best_pg;
  result.iterations = state.evaluations;
  result.converged = state.converged;
  return result;
}

}  // namespace tava

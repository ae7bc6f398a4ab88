// Beta trust dynamics and the estimation of their parameters from trust reports (model.md §3,
// paper eqs. 2–4).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace tava {

// θ = (α0, β0, v_s, v_f).
struct TrustParams {
  double alpha0 = 1.0;
  double beta0 = 1.0;
  double v_s = 20.0;
  double v_f = 30.0;
};

// α_i = α0 + v_s·S_i, β_i = β0 + v_f·F_i; trust t_i ~ Beta(α_i, β_i).
struct BetaShape {
  double alpha;
  double beta;
  [[nodiscard]] double mean() const { return alpha / (alpha + beta); }
};
BetaShape trust_distribution(const TrustParams& theta, int successes, int failures);
double expected_trust(const TrustParams& theta, int successes, int failures);

// Estimator bounds (model.md §3): α0, β0 ∈ [1, 200], v_s, v_f ∈ [0.1, 200].
struct TrustBounds {
  double shape_lo = 1.0, shape_hi = 200.0;
  double rate_lo = 0.1, rate_hi = 200.0;
  [[nodiscard]] std::array<double, 4> lower() const { return {shape_lo, shape_lo, rate_lo, rate_lo}; }
  [[nodiscard]] std::array<double, 4> upper() const { return {shape_hi, shape_hi, rate_hi, rate_hi}; }
};

// An optional prior over θ for maximum a-posteriori estimation: independent Gamma(shape_k, rate_k) on each
// parameter (shape ≥ 1 keeps the objective concave). Fitted to a population with fit_population_prior().
struct TrustPrior {
  std::array<double, 4> shape{1, 1, 1, 1};
  std::array<double, 4> rate{0, 0, 0, 0};
  [[nodiscard]] double log_density(const TrustParams& theta) const;  // up to a constant
};
// Method-of-moments Gamma per parameter over a population of θ (values clamped into the bounds first),
// with the shape floored at 1. Throws InvalidInput for fewer than 2 members.
TrustPrior fit_population_prior(std::span<const TrustParams> population, const TrustBounds& bounds);

enum class TrustEstimation { maximum_likelihood, maximum_a_posteriori };
std::string_view to_string(TrustEstimation estimation);

struct TrustFitOptions {
  TrustBounds bounds;
  double report_floor = 0.01;  // reports are clipped to [floor, ceiling] (model.md §3)
  double report_ceiling = 0.99;
  double initial_v_s = 20.0;
  double initial_v_f = 30.0;
  double gradient_tolerance = 1e-6;  // converged when the projected-gradient norm is below this
  int max_evaluations = 5000;
  TrustEstimation estimation = TrustEstimation::maximum_likelihood;
  TrustPrior prior;  // used only for maximum_a_posteriori
};

struct TrustFit {
  TrustParams theta;
  double log_likelihood = 0.0;  // ℓ(θ) = Σ_j log BetaPDF(t_j; α_j, β_j), of the clipped reports
  double log_posterior = 0.0;   // ℓ(θ) + log prior(θ) (= log_likelihood for maximum likelihood)
  double projected_gradient_norm = 0.0;
  int iterations = 0;  // objective-and-gradient evaluations
  bool converged = false;
};

// A memo of trust fits shared by estimators, e.g. by every simulated mission of a calibration: a fit is a
// function of the estimator's options, its reports and the start, so an estimator whose 128-bit digest of those
// equals an earlier one's takes that fit instead of refitting (the same result, bit for bit). Thread-safe; when it
// holds `capacity` fits it forgets them all (only the speed depends on what it holds).
class TrustFitCache {
 public:
  using Key = std::array<std::uint64_t, 2>;
  explicit TrustFitCache(std::size_t capacity = std::size_t{1} << 21);
  [[nodiscard]] std::optional<TrustFit> find(const Key& key) const;
  void insert(const Key& key, const TrustFit& fit);
  [[nodiscard]] std::size_t hits() const;
  [[nodiscard]] std::size_t size() const;

 private:
  struct Hash {
    std::size_t operator()(const Key& k) const {
      return static_cast<std::size_t>(k[0] ^ (k[1] * 0x9E3779B97F4A7C15ULL));
    }
  };
  static constexpr std::size_t kShards = 64;
  struct Shard {
    mutable std::mutex mutex;
    std::unordered_map<Key, TrustFit, Hash> fits;
    mutable std::size_t hits = 0;
  };
  std::size_t capacity_;
  std::unique_ptr<Shard[]> shards_;
};

// Holds the reports of one mission and refits θ after each (warm-started from the previous estimate).
class TrustEstimator {
 public:
  explicit TrustEstimator(TrustFitOptions options = {});

  // Adds a report with the robot's success and failure counts at the time of the report.
  // report is in [0, 1] (slider / 100); throws InvalidInput outside.
  void add_report(int successes, int failures, double report);
  // Maximizes the objective from `start` (clipped into the bounds). Throws StateError without reports.
  TrustFit fit(const TrustParams& start);
  // The initial guess from the pre-mission report t0: α0 = 100·t0, β0 = 100·(1 − t0), v_s, v_f from options.
  [[nodiscard]] TrustParams initial_guess(double initial_report) const;

  // Objective and gradient (∂/∂α0, ∂/∂β0, ∂/∂v_s, ∂/∂v_f) at θ; gradient may be empty.
  [[nodiscard]] double log_likelihood(const TrustParams& theta, std::span<double> gradient = {}) const;
  [[nodiscard]] double objective(const TrustParams& theta, std::span<double> gradient = {}) const;
  [[nodiscard]] double projected_gradient_norm(const TrustParams& theta) const;
  [[nodiscard]] std::size_t num_reports() const { return reports_.size(); }
  [[nodiscard]] const TrustFitOptions& options() const { return options_; }
  [[nodiscard]] double clip(double report) const;
  // Fits are looked up in (and added to) `cache` from now on; null: none.
  void use_cache(std::shared_ptr<TrustFitCache> cache) { cache_ = std::move(cache); }

 private:
  struct Report {
    double successes, failures, log_t, log_1mt;
  };
  TrustFit fit_uncached(const TrustParams& start);
  TrustFitOptions options_;
  std::vector<Report> reports_;
  std::shared_ptr<TrustFitCache> cache_;
  TrustFitCache::Key digest_{};  // of the options and the reports so far
};

}  // namespace tava

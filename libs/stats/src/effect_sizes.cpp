#include "tava/stats/effect_sizes.hpp"

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/non_central_f.hpp>
#include <boost/math/distributions/non_central_t.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <boost/math/tools/roots.hpp>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace tava::stats {

namespace {

using Policy =
    boost::math::policies::policy<boost::math::policies::underflow_error<boost::math::policies::ignore_error>,
                                  boost::math::policies::overflow_error<boost::math::policies::ignore_error>>;

void check_confidence(double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("confidence level " + std::to_string(confidence) + ": must lie in (0, 1)");
  }
}

void check_df(double df, const char* name) {
  if (!(df > 0.0) || !std::isfinite(df)) {
    throw std::invalid_argument(std::string(name) + " " + std::to_string(df) + ": must be a finite number > 0");
  }
}

// The x in [lo, hi] where the decreasing g crosses 0 (g(lo) > 0 > g(hi)), to ~1e-14 relative.
template <class G>
double decreasing_root(G g, double lo, double hi, double g_lo, double g_hi) {
  std::uintmax_t iterations = 200;
  const auto [a, b] = boost::math::tools::toms748_solve(
      g, lo, hi, g_lo, g_hi, boost::math::tools::eps_tolerance<double>(46), iterations, Policy());
  return a + (b - a) / 2.0;
}

// The noncentrality λ ≥ 0 of F(df1, df2, λ) with P(F' ≤ f) = target; 0 when already P(F ≤ f) ≤ target.
double f_noncentrality(double f, double df1, double df2, double target) {
  const auto g = [&](double lambda) {
    if (lambda == 0.0)
      return boost::math::cdf(boost::math::fisher_f_distribution<double, Policy>(df1, df2), f) - target;
    return boost::math::cdf(boost::math::non_central_f_distribution<double, Policy>(df1, df2, lambda), f) - target;
  };
  const double g0 = g(0.0);
  if (g0 <= 0.0) return 0.0;
  double lo = 0.0, g_lo = g0, hi = std::max(1.0, f * df1), g_hi = g(hi);
  while (g_hi > 0.0) {  // the cdf falls to 0 as λ grows: this ends
    lo = hi;
    g_lo = g_hi;
    hi *= 2.0;
    g_hi = g(hi);
  }
  return decreasing_root(g, lo, hi, g_lo, g_hi);
}

// The δ of t(df, δ) with P(T ≤ t) = target.
double t_noncentrality(double t, double df, double target) {
  const auto g = [&](double delta) {
    return boost::math::cdf(boost::math::non_central_t_distribution<double, Policy>(df, delta), t) - target;
  };
  double step = 1.0 + std::fabs(t);
  double lo = t - step, hi = t + step, g_lo = g(lo), g_hi = g(hi);
  while (g_lo <= 0.0) {
    hi = lo;
    g_hi = g_lo;
    lo -= step *= 2.0;
    g_lo = g(lo);
  }
  while (g_hi >= 0.0) {
    lo = hi;
    g_lo = g_hi;
    hi += step *= 2.0;
    g_hi = g(hi);
  }
  return decreasing_root(g, lo, hi, g_lo, g_hi);
}

}  // namespace

Interval partial_eta_squared_ci(double f, double df1, double df2, double confidence, Alternative alternative) {
  check_confidence(confidence);
  check_df(df1, "df1");
  check_df(df2, "df2");
  if (!(f >= 0.0)) throw std::invalid_argument("F " + std::to_string(f) + ": must be a number >= 0");
  if (std::isinf(f)) return {1.0, 1.0};
  const double level = alternative == Alternative::two_sided ? confidence : 2.0 * confidence - 1.0;
  const double alpha = 1.0 - level;
  const auto eta = [&](double lambda) { return lambda / (lambda + df2); };
  Interval ci;
  ci.lower = eta(f_noncentrality(f, df1, df2, 1.0 - alpha / 2.0));
  ci.upper = alternative == Alternative::two_sided ? eta(f_noncentrality(f, df1, df2, alpha / 2.0)) : 1.0;
  return ci;
}

Interval t_noncentrality_ci(double t, double df, double confidence) {
  check_confidence(confidence);
  check_df(df, "df");
  if (!std::isfinite(t)) throw std::invalid_argument("t " + std::to_string(t) + ": must be finite");
  const double alpha = 1.0 - confidence;
  return {t_noncentrality(t, df, 1.0 - alpha / 2.0), t_noncentrality(t, df, alpha / 2.0)};
}

double t_quantile(double p, double df) {
  check_df(df, "df");
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("probability " + std::to_string(p) + ": must lie in (0, 1)");
  return boost::math::quantile(boost::math::students_t_distribution<double, Policy>(df), p);
}

}  // namespace tava::stats

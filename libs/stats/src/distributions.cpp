#include "tava/stats/distributions.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>

namespace tava::stats {

namespace {
// Report underflow as 0 and never throw on overflow: tail probabilities are in [0, 1].
using Policy =
    boost::math::policies::policy<boost::math::policies::underflow_error<boost::math::policies::ignore_error>,
                                  boost::math::policies::overflow_error<boost::math::policies::ignore_error>>;
}  // namespace

double f_upper_tail(double f, double df1, double df2) {
  if (std::isinf(f)) return 0.0;
  if (f <= 0.0) return 1.0;
  return boost::math::cdf(boost::math::complement(boost::math::fisher_f_distribution<double, Policy>(df1, df2), f));
}

double chi_square_upper_tail(double x, double df) {
  if (std::isinf(x)) return 0.0;
  if (x <= 0.0) return 1.0;
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared_distribution<double, Policy>(df), x));
}

double t_two_sided(double t, double df) {
  if (std::isinf(t)) return 0.0;
  const double p = 2.0 * boost::math::cdf(boost::math::complement(
                             boost::math::students_t_distribution<double, Policy>(df), std::fabs(t)));
  return std::min(1.0, p);
}

}  // namespace tava::stats

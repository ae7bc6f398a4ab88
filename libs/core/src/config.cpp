#include "tava/core/config.hpp"

#include "tava/core/error.hpp"

namespace tava {

std::string_view to_string(IrlTrust source) {
  return source == IrlTrust::last_report ? "last-report" : "estimate";
}

void ModelConfig::validate() const {
  const auto check = [](const char* what, double value, Range r) { require_in_range(what, value, r); };
  check("kappa", kappa, model_range::kappa);
  check("gamma", gamma, model_range::gamma);
  check("grid step", grid_step, model_range::grid_step);
  check("trust shape lower bound", trust.bounds.shape_lo, model_range::bound);
  check("trust shape upper bound", trust.bounds.shape_hi, model_range::bound);
  check("trust rate lower bound", trust.bounds.rate_lo, model_range::bound);
  check("trust rate upper bound", trust.bounds.rate_hi, model_range::bound);
  check("trust report floor", trust.report_floor, model_range::report_floor);
  check("trust report ceiling", trust.report_ceiling, model_range::report_ceiling);
  check("initial v_s", trust.initial_v_s, model_range::initial_rate);
  check("initial v_f", trust.initial_v_f, model_range::initial_rate);
  check("trust gradient tolerance", trust.gradient_tolerance, model_range::gradient_tolerance);
  check("trust max evaluations", trust.max_evaluations, model_range::max_evaluations);
}

}  // namespace tava

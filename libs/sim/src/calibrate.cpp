#include "tava/sim/calibrate.hpp"

#include <nlopt.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "tava/core/error.hpp"
#include "tava/sim/study_runner.hpp"
#include "tava/sim/summary.hpp"
#include "tava/stats/distributions.hpp"
#include "tava/stats/table.hpp"
#include "tava/study/measures.hpp"

namespace tava::sim {

namespace {

std::vector<std::string> csv_fields(std::string_view line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',')
      out.emplace_back();
    else if (c != '\r')
      out.back() += c;
  }
  for (auto& f : out) {
    const auto a = f.find_first_not_of(' '), b = f.find_last_not_of(' ');
    f = a == std::string::npos ? "" : f.substr(a, b - a + 1);
  }
  return out;
}

double to_number(const std::string& text, bool& ok) {
  double v = 0.0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  ok = !text.empty() && ec == std::errc() && end == text.data() + text.size() && std::isfinite(v);
  return v;
}

std::string num(double v, int precision = 6) {
  if (!std::isfinite(v)) return "NaN";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, v);
  return buf;
}

// t_{0.975, df} by bisection on the two-sided tail.
double t_critical(double df) {
  double lo = 0.0, hi = 1000.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (stats::t_two_sided(mid, df) > 0.05 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct ParamInfo {
  std::string_view name;
  Range bounds;  // default search bounds
  Range range;   // accepted by the study file
};
// Default search bounds (docs/population.md): plausible participant pools and worlds, inside the key's range.
constexpr ParamInfo kParams[] = {
    {"follow_rate", {0.0, 1.0}, {0.0, 1.0}},
    {"kappa", {0.0, 3.0}, {0.0, 1e9}},
    {"health_weight", {0.3, 0.95}, {1e-6, 1.0 - 1e-6}},
    {"preference_noise_sd", {0.0, 0.3}, {0.0, 1.0}},
    {"scan_a", {1.0, 30.0}, layout_range::scan},
    {"scan_b", {1.0, 60.0}, layout_range::scan},
    {"threat_fraction", {0.3, 0.8}, layout_range::threat_fraction},
    {"health_loss", {1.0, 15.0}, {0.0, 1e6}},
};

const ParamInfo& info(const std::string& name) {
  for (const auto& p : kParams)
    if (p.name == name) return p;
  std::string names;
  for (const auto& p : kParams) names += (names.empty() ? "" : ", ") + std::string(p.name);
  throw InvalidInput("--fit: '" + name + "' is not a calibratable parameter (" + names + ")");
}

}  // namespace

std::vector<TargetRow> parse_targets(std::string_view csv, const std::string& source) {
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start < csv.size();) {
    const std::size_t end = std::min(csv.find('\n', start), csv.size());
    lines.push_back(csv.substr(start, end - start));
    start = end + 1;
  }
  while (!lines.empty() && csv_fields(lines.back()) == std::vector<std::string>{""}) lines.pop_back();
  const std::vector<std::string> header{"measure", "strategy", "mean", "sd", "n"};
  if (lines.empty() || csv_fields(lines[0]) != header) {
    throw InvalidInput(source + ":1: the header must be 'measure,strategy,mean,sd,n'");
  }
  std::vector<TargetRow> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::string where = source + ":" + std::to_string(i + 1) + ": ";
    const auto f = csv_fields(lines[i]);
    if (f.size() != header.size()) {
      throw InvalidInput(where + "has " + std::to_string(f.size()) + " fields, needs 5 (measure,strategy,mean,sd,n)");
    }
    TargetRow r;
    r.measure = f[0];
    r.strategy = f[1];
    const study::Measure* m = nullptr;
    for (const auto& candidate : study::table1_measures())
      if (candidate.column == r.measure) m = &candidate;
    if (m == nullptr) {
      std::string names;
      for (const auto& c : study::table1_measures()) names += (names.empty() ? "" : ", ") + std::string(c.column);
      throw InvalidInput(where + "measure: '" + r.measure + "' is not a column of Table 1 (" + names + ")");
    }
    r.simulated = m->simulated;
    if (!strategy_from_string(r.strategy)) {
      throw InvalidInput(where + "strategy: '" + r.strategy +
                         "' is not a strategy (non-learner, non-adaptive-learner, adaptive-learner, aligned)");
    }
    bool ok = false;
    r.mean = to_number(f[2], ok);
    if (!ok) throw InvalidInput(where + "mean: '" + f[2] + "' is not a finite number");
    r.sd = to_number(f[3], ok);
    if (!ok || r.sd <= 0.0) throw InvalidInput(where + "sd: '" + f[3] + "' is not a number > 0");
    const double n = to_number(f[4], ok);
    if (!ok || n != std::floor(n) || n < 2 || n > 1e7) {
      throw InvalidInput(where + "n: '" + f[4] + "' is not an integer in [2, 10000000]");
    }
    r.n = static_cast<int>(n);
    for (const auto& earlier : rows) {
      if (earlier.measure == r.measure && earlier.strategy == r.strategy) {
        throw InvalidInput(where + "measure, strategy: " + r.measure + ", " + r.strategy + " appears twice");
      }
    }
    rows.push_back(std::move(r));
  }
  if (std::none_of(rows.begin(), rows.end(), [](const TargetRow& r) { return r.simulated; })) {
    throw InvalidInput(source + ": no row of a simulated measure (" + [] {
      std::string s;
      for (const auto& c : study::simulated_measures()) s += (s.empty() ? "" : ", ") + c;
      return s;
    }() + ")");
  }
  return rows;
}

std::vector<Moment> simulate_moments(const study::Study& study, int participants, std::uint64_t seed, int threads) {
  const StudyRunner runner(study);
  MeasureSummary summary;
  RunOptions o;
  o.seed = seed;
  o.first = 0;
  o.last = participants;
  o.threads = threads;
  o.format_csv = false;
  runner.run(o, [&](ParticipantResult&& r) {
    for (const auto& row : r.missions) summary.add(row);
  });
  std::vector<Moment> out;
  const auto& measures = study::simulated_measures();
  for (const auto& strategy : summary.strategies()) {
    const auto cells = summary.cells(strategy);
    for (std::size_t k = 0; k < measures.size(); ++k) {
      out.push_back({measures[k], strategy, cells[k].mean, cells[k].sd, cells[k].n});
    }
  }
  return out;
}

namespace {
const Moment& find_moment(const std::vector<Moment>& moments, const TargetRow& t) {
  for (const auto& m : moments)
    if (m.measure == t.measure && m.strategy == t.strategy) return m;
  throw InvalidInput("target " + t.measure + ", " + t.strategy + ": the study simulates no such strategy");
}
}  // namespace

std::vector<FitRow> compare(const std::vector<TargetRow>& targets, const std::vector<Moment>& moments) {
  std::vector<FitRow> rows;
  for (const auto& t : targets) {
    if (!t.simulated) continue;
    const Moment& m = find_moment(moments, t);
    FitRow r{t, m.mean, m.sd};
    r.z_mean = (m.mean - t.mean) / (t.sd / std::sqrt(static_cast<double>(t.n)));
    r.z_sd = (m.sd - t.sd) / (t.sd / std::sqrt(2.0 * (t.n - 1)));
    rows.push_back(r);
  }
  return rows;
}

double distance(const std::vector<FitRow>& rows) {
  double d = 0.0;
  for (const auto& r : rows) d += r.z_mean * r.z_mean + r.z_sd * r.z_sd;
  return d;
}

const std::vector<std::string>& calibration_parameters() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& p : kParams) v.emplace_back(p.name);
    return v;
  }();
  return names;
}

Range default_bounds(const std::string& name) {
  return info(name).bounds;
}
Range parameter_range(const std::string& name) {
  return info(name).range;
}

namespace {
// health_weight and health_loss are keys of the paper's task (docs/scenarios.md): a study with its own
// [[objective]] tables or population.weights has no such value to fit.
void check_applies(const study::Study& s, const std::string& name) {
  if (name == "health_weight" && (s.task_tables || s.population.weights)) {
    throw InvalidInput(
        "--fit: 'health_weight' is the paper's task's population.health_weight; this study's weights "
        "are population.weights (Dirichlet over its objectives), which calibrate cannot fit yet");
  }
  if (name == "health_loss" && s.task_tables) {
    throw InvalidInput(
        "--fit: 'health_loss' is the paper's task's [world] health_loss; this study's world costs are "
        "its [[objective]] tables");
  }
}
}  // namespace

double get_parameter(const study::Study& s, const std::string& name) {
  info(name);
  check_applies(s, name);
  if (name == "follow_rate") return s.population.follow_rate.mean();
  if (name == "kappa") return s.population.kappa.mean();
  if (name == "health_weight") return s.population.health_weight.mean();
  if (name == "preference_noise_sd") return s.population.preference_noise_sd;
  if (name == "scan_a") return s.layout.scan_a;
  if (name == "scan_b") return s.layout.scan_b;
  if (name == "threat_fraction") return s.layout.threat_fraction;
  return s.costs.health_loss;
}

void set_parameter(study::Study& s, const std::string& name, double v) {
  info(name);
  check_applies(s, name);
  if (name == "follow_rate")
    s.population.follow_rate = study::Distribution::constant(v);
  else if (name == "kappa")
    s.population.kappa = study::Distribution::constant(v);
  else if (name == "health_weight") {
    // Keeps the beta's concentration (a constant or uniform weight becomes a constant at v).
    auto& hw = s.population.health_weight;
    hw = hw.kind == study::Distribution::Kind::beta ? study::Distribution::beta(v, hw.b)
                                                    : study::Distribution::constant(v);
  } else if (name == "preference_noise_sd")
    s.population.preference_noise_sd = v;
  else if (name == "scan_a")
    s.layout.scan_a = v;
  else if (name == "scan_b")
    s.layout.scan_b = v;
  else if (name == "threat_fraction")
    s.layout.threat_fraction = v;
  else
    s.costs.health_loss = v;
}

namespace {

struct Objective {
  const study::Study& base;
  const std::vector<TargetRow>& targets;
  const CalibrateOptions& options;
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;  // normalised
  nlopt_opt opt = nullptr;

  study::Study at(const double* x) const {
    study::Study s = base;
    for (std::size_t i = 0; i < options.parameters.size(); ++i) {
      const auto& p = options.parameters[i];
      set_parameter(s, p.name, p.lo + std::clamp(x[i], 0.0, 1.0) * (p.hi - p.lo));
    }
    return s;
  }
  double value(const double* x) {
    const study::Study s = at(x);
    const double d =
        distance(compare(targets, simulate_moments(s, options.participants, options.seed, options.threads)));
    ++evaluations;
    if (d < best) best = d, best_x.assign(x, x + options.parameters.size());
    if (options.progress) options.progress(evaluations, best);
    return d;
  }
  static double call(unsigned n, const double* x, double* grad, void* data) {
    (void)n, (void)grad;
    auto* self = static_cast<Objective*>(data);
    if (self->options.stop != nullptr && self->options.stop->load()) {
      nlopt_force_stop(self->opt);
      return self->best;
    }
    return self->value(x);
  }
};

}  // namespace

CalibrationResult calibrate(const study::Study& base, const std::vector<TargetRow>& targets,
                            const CalibrateOptions& options) {
  const auto k = static_cast<unsigned>(options.parameters.size());
  if (k == 0) throw InvalidInput("--fit: names no parameter");
  for (std::size_t i = 0; i < k; ++i) {
    const auto& p = options.parameters[i];
    const Range r = parameter_range(p.name);
    if (!(p.lo < p.hi) || p.lo < r.lo || p.hi > r.hi) {
      throw InvalidInput("--bounds " + p.name + ": " + format_value(p.lo) + ":" + format_value(p.hi) +
                         " must be lo < hi inside [" + format_value(r.lo) + ", " + format_value(r.hi) + "]");
    }
    for (std::size_t j = 0; j < i; ++j)
      if (options.parameters[j].name == p.name) throw InvalidInput("--fit: '" + p.name + "' appears twice");
  }
  if (options.participants < 2) throw InvalidInput("--participants: needs at least 2");
  {
    study::Study probe = base;  // a parameter the study cannot take (e.g. follow_rate of a disuse population) fails now
    for (const auto& p : options.parameters) set_parameter(probe, p.name, 0.5 * (p.lo + p.hi));
    probe.validate();
  }

  CalibrationResult result;
  result.parameters = options.parameters;
  Objective objective{base, targets, options, 0, std::numeric_limits<double>::infinity(), {}, nullptr};
  std::vector<double> x(k), lo(k, 0.0), hi(k, 1.0), step(k, 0.2);
  for (unsigned i = 0; i < k; ++i) {
    const auto& p = options.parameters[i];
    const double v = std::clamp(get_parameter(base, p.name), p.lo, p.hi);
    result.start.push_back(v);
    x[i] = (v - p.lo) / (p.hi - p.lo);
    if (x[i] + step[i] > 1.0) step[i] = -step[i];  // the first simplex stays inside the bounds
  }
  result.start_distance = objective.value(x.data());

  nlopt_opt opt = nlopt_create(NLOPT_LN_NELDERMEAD, k);
  objective.opt = opt;
  nlopt_set_lower_bounds(opt, lo.data());
  nlopt_set_upper_bounds(opt, hi.data());
  nlopt_set_initial_step(opt, step.data());
  nlopt_set_min_objective(opt, &Objective::call, &objective);
  nlopt_set_xtol_rel(opt, options.tolerance);
  nlopt_set_ftol_abs(opt, 1e-6);
  nlopt_set_maxeval(opt, std::max(1, options.max_evaluations - 1));
  double minimum = 0.0;
  const nlopt_result status = nlopt_optimize(opt, x.data(), &minimum);
  nlopt_destroy(opt);
  if (status < 0 && status != NLOPT_FORCED_STOP && status != NLOPT_ROUNDOFF_LIMITED) {
    throw Error("calibrate: NLopt failed (" + std::to_string(static_cast<int>(status)) + ")", ExitCode::software);
  }
  result.interrupted = options.stop != nullptr && options.stop->load();

  const std::vector<double> best = objective.best_x;
  result.fitted = objective.at(best.data());
  for (unsigned i = 0; i < k; ++i) result.values.push_back(get_parameter(result.fitted, options.parameters[i].name));
  result.rows = compare(targets, simulate_moments(result.fitted, options.participants, options.seed, options.threads));
  result.distance = distance(result.rows);

  result.se.assign(k, std::numeric_limits<double>::quiet_NaN());
  result.se_method = "none";
  if (options.standard_errors && !result.interrupted) {
    // Hessian of D in the parameters' own units by central differences around the optimum (clamped into the
    // bounds: a one-sided step there).
    std::vector<double> h(k), centre(best);
    for (unsigned i = 0; i < k; ++i) {
      h[i] = 0.05;
      centre[i] = std::clamp(centre[i], h[i], 1.0 - h[i]);
    }
    const auto f = [&](std::vector<double> y) { return objective.value(y.data()); };
    const double f0 = f(centre);
    std::vector<double> H(k * k, 0.0), plus(k), minus(k);
    for (unsigned i = 0; i < k; ++i) {
      auto y = centre;
      y[i] += h[i], plus[i] = f(y);
      y[i] -= 2 * h[i], minus[i] = f(y);
      H[i * k + i] = (plus[i] - 2 * f0 + minus[i]) / (h[i] * h[i]);
    }
    for (unsigned i = 0; i < k; ++i) {
      for (unsigned j = i + 1; j < k; ++j) {
        auto y = centre;
        double s = 0.0;
        for (int a : {1, -1})
          for (int b : {1, -1}) {
            y[i] = centre[i] + a * h[i], y[j] = centre[j] + b * h[j];
            s += a * b * f(y);
          }
        H[i * k + j] = H[j * k + i] = s / (4 * h[i] * h[j]);
      }
    }
    // Cov (normalised) = 2·H⁻¹ by Gauss–Jordan; a non-positive pivot leaves every se NaN, then the diagonal alone.
    std::vector<double> A(H), inv(k * k, 0.0);
    for (unsigned i = 0; i < k; ++i) inv[i * k + i] = 1.0;
    bool definite = true;
    for (unsigned c = 0; c < k && definite; ++c) {
      const double pivot = A[c * k + c];
      if (!(pivot > 1e-12)) {
        definite = false;
        break;
      }
      for (unsigned j = 0; j < k; ++j) A[c * k + j] /= pivot, inv[c * k + j] /= pivot;
      for (unsigned r = 0; r < k; ++r) {
        if (r == c) continue;
        const double factor = A[r * k + c];
        for (unsigned j = 0; j < k; ++j)
          A[r * k + j] -= factor * A[c * k + j], inv[r * k + j] -= factor * inv[c * k + j];
      }
    }
    for (unsigned i = 0; i < k; ++i) {
      const double width = options.parameters[i].hi - options.parameters[i].lo;
      const double var = definite ? 2.0 * inv[i * k + i] : (H[i * k + i] > 0 ? 2.0 / H[i * k + i] : -1.0);
      if (var > 0) result.se[i] = std::sqrt(var) * width;
    }
    result.se_method = definite ? "curvature" : "curvature (diagonal: the Hessian is not positive definite)";
  }
  result.evaluations = objective.evaluations;
  return result;
}

std::vector<CiRow> ci_check(const std::vector<TargetRow>& targets, const std::vector<Moment>& moments) {
  std::vector<CiRow> rows;
  for (const auto& t : targets) {
    if (!t.simulated) continue;
    const Moment& m = find_moment(moments, t);
    const double half = t_critical(t.n - 1.0) * t.sd / std::sqrt(static_cast<double>(t.n));
    rows.push_back({t, t.mean - half, t.mean + half, m.mean, m.mean >= t.mean - half && m.mean <= t.mean + half});
  }
  return rows;
}

std::string fit_csv(const std::vector<FitRow>& rows) {
  std::string o = "measure,strategy,target_mean,target_sd,n,sim_mean,sim_sd,z_mean,z_sd\n";
  for (const auto& r : rows) {
    o += r.target.measure + "," + r.target.strategy + "," + num(r.target.mean) + "," + num(r.target.sd) + "," +
         std::to_string(r.target.n) + "," + num(r.sim_mean) + "," + num(r.sim_sd) + "," + num(r.z_mean, 4) + "," +
         num(r.z_sd, 4) + "\n";
  }
  return o;
}

std::string parameters_csv(const CalibrationResult& result) {
  std::string o = "name,value,lo,hi,se,start\n";
  for (std::size_t i = 0; i < result.parameters.size(); ++i) {
    const auto& p = result.parameters[i];
    o += p.name + "," + num(result.values[i]) + "," + num(p.lo) + "," + num(p.hi) + "," + num(result.se[i], 4) + "," +
         num(result.start[i]) + "\n";
  }
  return o;
}

std::string validation_csv(const std::vector<ValidationBlock>& blocks) {
  std::string o = "population,measure,strategy,target_mean,ci_lo,ci_hi,sim_mean,inside\n";
  for (const auto& b : blocks)
    for (const auto& r : b.rows) {
      o += b.population + "," + r.target.measure + "," + r.target.strategy + "," + num(r.target.mean) + "," +
           num(r.lo, 4) + "," + num(r.hi, 4) + "," + num(r.sim_mean, 4) + "," + (r.inside ? "yes" : "no") + "\n";
    }
  return o;
}

std::string fit_html(const CalibrationResult& result, const std::string& target_source,
                     const std::vector<ValidationBlock>& validation, const std::string& validation_source) {
  using stats::html_escape;
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>tava calibrate</title>\n<style>\n"
      "body{font-family:Helvetica,Arial,'DejaVu Sans',sans-serif;margin:24px "
      "auto;max-width:1100px;color:#222;line-height:1.45}\n"
      "h1{font-size:26px;margin-bottom:4px}h2{font-size:21px;border-bottom:2px solid "
      "#0072B2;padding-bottom:4px;margin-top:36px}\n"
      "table{border-collapse:collapse;margin:8px 0;font-size:14px}\n"
      "th,td{padding:5px 10px;border-bottom:1px solid #ddd}thead th{border-bottom:2px solid #444;background:#f5f7fa}\n"
      "td.r,th.r{text-align:right}tbody tr:nth-child(even){background:#fafafa}td.no{color:#b00}\n"
      ".note{font-size:12.5px;color:#555;margin:2px 0}.meta{color:#555;font-size:14px}\n"
      "code{background:#f2f2f2;padding:1px 4px;border-radius:3px}\n"
      "</style>\n</head>\n<body>\n";
  h += "<h1>Calibration</h1>\n<p class=\"meta\">Study <code>" + html_escape(result.fitted.name) +
       "</code> · target <code>" + html_escape(target_source) +
       "</code> · written by <code>tava calibrate</code> · distance " + num(result.distance, 5) + " (start " +
       num(result.start_distance, 5) + ") after " + std::to_string(result.evaluations) + " evaluations" +
       (result.interrupted ? " · <b>interrupted</b>" : "") + "</p>\n";
  h += "<h2>Parameters</h2>\n<table>\n<thead><tr><th>parameter</th><th class=\"r\">value</th><th class=\"r\">SE</th>"
       "<th class=\"r\">bounds</th><th class=\"r\">start</th></tr></thead>\n<tbody>\n";
  for (std::size_t i = 0; i < result.parameters.size(); ++i) {
    const auto& p = result.parameters[i];
    h += "<tr><td>" + html_escape(p.name) + "</td><td class=\"r\">" + num(result.values[i], 4) +
         "</td><td class=\"r\">" + num(result.se[i], 3) + "</td><td class=\"r\">" + num(p.lo, 4) + " – " +
         num(p.hi, 4) + "</td><td class=\"r\">" + num(result.start[i], 4) + "</td></tr>\n";
  }
  h += "</tbody>\n</table>\n<p class=\"note\">SE: " + html_escape(result.se_method) +
       " of the distance at the optimum (Cov ≈ 2·H⁻¹).</p>\n";
  h += "<h2>Target and simulation</h2>\n<table>\n<thead><tr><th>measure</th><th>strategy</th><th class=\"r\">target "
       "mean ± SD</th><th class=\"r\">n</th><th class=\"r\">simulated mean ± SD</th><th class=\"r\">z (mean)</th>"
       "<th class=\"r\">z (SD)</th></tr></thead>\n<tbody>\n";
  for (const auto& r : result.rows) {
    h += "<tr><td>" + html_escape(r.target.measure) + "</td><td>" + html_escape(r.target.strategy) +
         "</td><td class=\"r\">" + num(r.target.mean, 4) + " ± " + num(r.target.sd, 3) + "</td><td class=\"r\">" +
         std::to_string(r.target.n) + "</td><td class=\"r\">" + num(r.sim_mean, 4) + " ± " + num(r.sim_sd, 3) +
         "</td><td class=\"r\">" + num(r.z_mean, 3) + "</td><td class=\"r\">" + num(r.z_sd, 3) + "</td></tr>\n";
  }
  h += "</tbody>\n</table>\n<p class=\"note\">z (mean) = (simulated − target) / (SD/√n); z (SD) = (simulated SD − "
       "target SD) / (SD/√(2(n−1))). Distance = Σ z².</p>\n";
  if (!validation.empty()) {
    h += "<h2>Out of sample: <code>" + html_escape(validation_source) +
         "</code></h2>\n<table>\n<thead><tr><th>measure"
         "</th><th>strategy</th><th class=\"r\">target mean</th><th class=\"r\">95 % CI</th>";
    for (const auto& b : validation) h += "<th class=\"r\">" + html_escape(b.population) + "</th>";
    h += "</tr></thead>\n<tbody>\n";
    for (std::size_t i = 0; i < validation.front().rows.size(); ++i) {
      const auto& r = validation.front().rows[i];
      h += "<tr><td>" + html_escape(r.target.measure) + "</td><td>" + html_escape(r.target.strategy) +
           "</td><td class=\"r\">" + num(r.target.mean, 4) + "</td><td class=\"r\">" + num(r.lo, 4) + " – " +
           num(r.hi, 4) + "</td>";
      for (const auto& b : validation) {
        const auto& c = b.rows[i];
        h += std::string("<td class=\"r") + (c.inside ? "" : " no") + "\">" + num(c.sim_mean, 4) +
             (c.inside ? " (inside)" : " (outside)") + "</td>";
      }
      h += "</tr>\n";
    }
    h += "</tbody>\n</table>\n";
  }
  return h + "</body>\n</html>\n";
}

}  // namespace tava::sim

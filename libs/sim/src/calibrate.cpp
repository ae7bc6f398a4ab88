#include "tava/sim/calibrate.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <variant>

#include "tava/core/error.hpp"
#include "tava/core/rng.hpp"
#include "tava/sim/study_runner.hpp"
#include "tava/sim/summary.hpp"
#include "tava/stats/csv.hpp"
#include "tava/stats/distributions.hpp"
#include "tava/stats/error.hpp"
#include "tava/stats/table.hpp"
#include "tava/study/measures.hpp"
#include "tava/study/params.hpp"

namespace tava::sim {

namespace {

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

// The calibratable keys: the study file's descriptors with search bounds (params.hpp), by path.
const std::vector<const study::Param*>& calibratables() {
  static const std::vector<const study::Param*> list = [] {
    std::vector<const study::Param*> v;
    for (const auto& param : study::study_params()) {
      if (!param.search) continue;
      if (!std::holds_alternative<study::NumberParam>(param.value) &&
          !std::holds_alternative<study::DistributionParam>(param.value)) {
        throw Error("calibrate: " + param.path() + " has search bounds but is neither a number nor a distribution",
                    ExitCode::software);
      }
      v.push_back(&param);
    }
    return v;
  }();
  return list;
}

const study::Param& info(const std::string& path) {
  for (const auto* param : calibratables())
    if (param->path() == path) return *param;
  throw InvalidInput("--fit: '" + path + "' is not a calibratable parameter (" + [] {
    std::string names;
    for (const auto& name : calibration_parameters()) names += (names.empty() ? "" : ", ") + name;
    return names;
  }() + ")");
}

}  // namespace

std::vector<TargetRow> parse_targets(std::string_view csv, const std::string& source) {
  const std::vector<std::string> header{"measure", "strategy", "mean", "sd", "n"};
  const stats::CsvTable table = stats::parse_csv(csv, source);
  if (table.header() != header) throw InvalidInput(source + ":1: the header must be 'measure,strategy,mean,sd,n'");
  std::vector<TargetRow> rows;
  for (std::size_t i = 0; i < table.num_rows(); ++i) {
    const std::string where = source + ":" + std::to_string(table.row_number(i)) + ": ";
    std::vector<std::string> f;
    for (std::size_t c = 0; c < header.size(); ++c) {
      const std::string& text = table.at(i, c);
      const auto a = text.find_first_not_of(' '), b = text.find_last_not_of(' ');
      f.push_back(a == std::string::npos ? "" : text.substr(a, b - a + 1));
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
    const auto mean = stats::parse_double(f[2]), sd = stats::parse_double(f[3]), n = stats::parse_double(f[4]);
    if (!mean) throw InvalidInput(where + "mean: '" + f[2] + "' is not a finite number");
    if (!sd || *sd <= 0.0) throw InvalidInput(where + "sd: '" + f[3] + "' is not a number > 0");
    if (!n || *n != std::floor(*n) || *n < 2 || *n > 1e7) {
      throw InvalidInput(where + "n: '" + f[4] + "' is not an integer in [2, 10000000]");
    }
    r.mean = *mean, r.sd = *sd, r.n = static_cast<int>(*n);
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

std::vector<Moment> simulate_moments(const study::Study& study, int participants, std::uint64_t seed, int threads,
                                     const std::shared_ptr<TrustFitCache>& trust_fit_cache) {
  const StudyRunner runner(study);
  MeasureSummary summary;
  RunOptions o;
  o.seed = seed;
  o.first = 0;
  o.last = participants;
  o.threads = threads;
  o.format_csv = false;
  o.trust_fit_cache = trust_fit_cache;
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
    // The target's sampling error and the simulation's own Monte-Carlo error (independent): a difference of
    // two means, of two SDs (normal approximation).
    const double n = t.n, n_sim = static_cast<double>(std::max(2L, m.n));
    r.z_mean = (m.mean - t.mean) / std::sqrt(t.sd * t.sd / n + m.sd * m.sd / n_sim);
    r.z_sd = (m.sd - t.sd) / std::sqrt(t.sd * t.sd / (2.0 * (n - 1)) + m.sd * m.sd / (2.0 * (n_sim - 1)));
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
    for (const auto* param : calibratables()) v.push_back(param->path());
    return v;
  }();
  return names;
}

Range default_bounds(const std::string& path) {
  return *info(path).search;
}

Range parameter_range(const std::string& path) {
  const auto& value = info(path).value;
  if (const auto* n = std::get_if<study::NumberParam>(&value)) return n->range;
  return std::get<study::DistributionParam>(value).values;
}

namespace {
const study::Param& applicable(const study::Study& s, const std::string& path) {
  const study::Param& param = info(path);
  if (const std::string why = study::unused_reason(param, s); !why.empty()) {
    throw InvalidInput("--fit: '" + path + "' " + why);
  }
  return param;
}
}  // namespace

double get_parameter(const study::Study& s, const std::string& path) {
  const auto& value = applicable(s, path).value;
  if (const auto* n = std::get_if<study::NumberParam>(&value)) return n->cref(s);
  return std::get<study::DistributionParam>(value).cref(s).mean();
}

void set_parameter(study::Study& s, const std::string& path, double v) {
  const auto& value = applicable(s, path).value;
  if (const auto* n = std::get_if<study::NumberParam>(&value)) {
    n->ref(s) = v;
    return;
  }
  // A distribution is fitted by its mean: a beta keeps its concentration, anything else becomes a constant.
  auto& d = std::get<study::DistributionParam>(value).ref(s);
  d = d.kind == study::Distribution::Kind::beta ? study::Distribution::beta(v, d.b) : study::Distribution::constant(v);
}

namespace {

// D as a function of the bound-normalised parameters, for one target table, participant count and seed.
struct Objective {
  const study::Study& base;
  std::vector<TargetRow> targets;
  const CalibrateOptions& options;
  int participants = 0;
  std::uint64_t seed = 0;
  int* evaluations = nullptr;            // shared by every stage of one calibration (the progress count)
  std::shared_ptr<TrustFitCache> cache;  // shared by every stage too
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
    const double d = distance(compare(targets, simulate_moments(s, participants, seed, options.threads, cache)));
    ++*evaluations;
    if (d < best) best = d, best_x.assign(x, x + options.parameters.size());
    if (options.progress) options.progress(*evaluations, best);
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
  // Nelder–Mead from x (normalised) with an initial simplex of `step` of the bounds; the best point is best_x.
  void minimise(std::vector<double> x, double step, int max_evaluations) {
    const auto k = static_cast<unsigned>(x.size());
    std::vector<double> lo(k, 0.0), hi(k, 1.0), steps(k, step);
    for (unsigned i = 0; i < k; ++i)
      if (x[i] + steps[i] > 1.0) steps[i] = -steps[i];  // the first simplex stays inside the bounds
    opt = nlopt_create(NLOPT_LN_NELDERMEAD, k);
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_initial_step(opt, steps.data());
    nlopt_set_min_objective(opt, &Objective::call, this);
    nlopt_set_xtol_rel(opt, options.tolerance);
    nlopt_set_ftol_abs(opt, 1e-6);
    nlopt_set_maxeval(opt, std::max(1, max_evaluations));
    double minimum = 0.0;
    const nlopt_result status = nlopt_optimize(opt, x.data(), &minimum);
    nlopt_destroy(opt);
    opt = nullptr;
    if (status < 0 && status != NLOPT_FORCED_STOP && status != NLOPT_ROUNDOFF_LIMITED) {
      throw Error("calibrate: NLopt failed (" + std::to_string(static_cast<int>(status)) + ")", ExitCode::software);
    }
  }
};

// 2·H⁻¹ of the curvature at `centre` (normalised), the parameters' own units; NaN where not identified.
void curvature_se(Objective& objective, const std::vector<double>& best, CalibrationResult& result) {
  const auto k = static_cast<unsigned>(best.size());
  const auto& parameters = result.parameters;
  // Hessian of D by central differences around the optimum (clamped into the bounds: a one-sided step there).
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
      for (unsigned j = 0; j < k; ++j) A[r * k + j] -= factor * A[c * k + j], inv[r * k + j] -= factor * inv[c * k + j];
    }
  }
  for (unsigned i = 0; i < k; ++i) {
    const double width = parameters[i].hi - parameters[i].lo;
    const double var = definite ? 2.0 * inv[i * k + i] : (H[i * k + i] > 0 ? 2.0 / H[i * k + i] : -1.0);
    if (var > 0) result.se[i] = std::sqrt(var) * width;
  }
  result.se_method = definite ? "curvature" : "curvature (diagonal: the Hessian is not positive definite)";
}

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
      if (options.parameters[j].name == p.name) {
        throw InvalidInput("--fit: '" + p.name + "' appears twice");
      }
  }
  if (options.participants < 2) throw InvalidInput("--participants: needs at least 2");
  if (options.starts < 1 || options.starts > 100) {
    throw InvalidInput("--starts: " + std::to_string(options.starts) + " must be in [1, 100]");
  }
  if (options.early_participants != 0 &&
      (options.early_participants < 2 || options.early_participants > options.participants)) {
    throw InvalidInput("--early-participants: " + std::to_string(options.early_participants) +
                       " must be 0 (off) or in [2, --participants = " + std::to_string(options.participants) + "]");
  }
  if (options.bootstrap < 0 || options.bootstrap > 10000) {
    throw InvalidInput("--bootstrap: " + std::to_string(options.bootstrap) + " must be in [0, 10000]");
  }
  if (options.profile_points != 0 && (options.profile_points < 3 || options.profile_points > 101)) {
    throw InvalidInput("--profile: " + std::to_string(options.profile_points) + " must be 0 (off) or in [3, 101]");
  }
  {
    study::Study probe = base;  // a parameter the study cannot take (e.g. follow_rate of a disuse population) fails now
    for (const auto& p : options.parameters) set_parameter(probe, p.name, 0.5 * (p.lo + p.hi));
    probe.validate();
  }

  CalibrationResult result;
  result.parameters = options.parameters;
  int evaluations = 0;
  const auto cache = std::make_shared<TrustFitCache>();
  const auto objective_for = [&](std::vector<TargetRow> rows, int participants, std::uint64_t seed) {
    return Objective{base, std::move(rows), options, participants,
                     seed, &evaluations,    cache,   std::numeric_limits<double>::infinity(),
                     {},   nullptr};
  };
  Objective objective = objective_for(targets, options.participants, options.seed);
  std::vector<double> x(k);
  for (unsigned i = 0; i < k; ++i) {
    const auto& p = options.parameters[i];
    const double v = std::clamp(get_parameter(base, p.name), p.lo, p.hi);
    result.start.push_back(v);
    x[i] = (v - p.lo) / (p.hi - p.lo);
  }
  result.start_distance = objective.value(x.data());
  // A start on a bound moves 10 % of the bounds inside: a simplex with a vertex on the bound collapses there.
  for (auto& xi : x) xi = std::clamp(xi, 0.1, 0.9);

  const auto stopped = [&] { return options.stop != nullptr && options.stop->load(); };
  const bool coarse = options.early_participants != 0 && options.early_participants < options.participants;
  const int first_budget = std::max(1, (options.max_evaluations - 1) * 2 / 3);
  // All stages together: max_evaluations, plus a first stage for every further start.
  const int total = options.max_evaluations + (options.starts - 1) * first_budget;
  if (options.starts > 1) {
    // Multi-start: the first stage from every start (on the early participants when coarse to fine), then the
    // rest from the best of them on all participants with a smaller simplex.
    Rng draws = Rng::derive(options.seed, {0x57A27});
    std::vector<double> best_x = x;
    double best = std::numeric_limits<double>::infinity();
    for (int s = 0; s < options.starts && !stopped(); ++s) {
      std::vector<double> from = x;
      if (s > 0)
        for (auto& v : from) v = 0.1 + 0.8 * draws.uniform();
      Objective first =
          objective_for(targets, coarse ? options.early_participants : options.participants, options.seed);
      first.minimise(from, 0.2, first_budget);
      CalibrationResult::Start start;
      for (unsigned i = 0; i < k; ++i) {
        const auto& p = options.parameters[i];
        start.values.push_back(p.lo + from[i] * (p.hi - p.lo));
      }
      start.distance = first.best;
      result.starts.push_back(start);
      if (first.best < best && !first.best_x.empty()) best = first.best, best_x = first.best_x;
    }
    if (!stopped()) objective.minimise(best_x, 0.05, std::max(1, total - evaluations));
    if (objective.best_x.empty()) objective.best_x = best_x;
  } else if (coarse) {
    // Coarse to fine: the first search on fewer participants (the first of the same common random numbers), then
    // the rest of the evaluations on all of them from its optimum with a smaller simplex.
    Objective early = objective_for(targets, options.early_participants, options.seed);
    early.minimise(x, 0.2, first_budget);
    if (!stopped()) {
      objective.minimise(early.best_x.empty() ? x : early.best_x, 0.05, std::max(1, total - evaluations));
    }
    if (objective.best_x.empty()) objective.best_x = x;
  } else {
    objective.minimise(x, 0.2, options.max_evaluations - 1);
  }
  // Nelder–Mead converges early on a rough surface: restart from the best point with a fresh simplex while the
  // evaluations last and a restart still improves the distance.
  for (double before = std::numeric_limits<double>::infinity(); !stopped() &&
                                                                total - evaluations > 2 * static_cast<int>(k) + 2 &&
                                                                objective.best < before - 1e-3 * std::abs(before);) {
    before = objective.best;
    objective.minimise(objective.best_x, 0.1, total - evaluations);
  }
  result.interrupted = stopped();

  const std::vector<double> best = objective.best_x;
  result.fitted = objective.at(best.data());
  for (unsigned i = 0; i < k; ++i) result.values.push_back(get_parameter(result.fitted, options.parameters[i].name));
  result.rows =
      compare(targets, simulate_moments(result.fitted, options.participants, options.seed, options.threads, cache));
  result.distance = distance(result.rows);

  result.se.assign(k, std::numeric_limits<double>::quiet_NaN());
  result.se_method = "none";
  if (options.standard_errors && !result.interrupted) {
    if (options.bootstrap > 0) {
      // Parametric bootstrap: every replicate redraws the target table from its sampling distribution and
      // simulates with another seed, then refits from the optimum; the SE is the replicates' SD.
      std::vector<std::vector<double>> draws;
      for (int b = 0; b < options.bootstrap && !stopped(); ++b) {
        Rng rng = Rng::derive(options.seed, {0xB0075, static_cast<std::uint64_t>(b)});
        std::vector<TargetRow> redrawn = targets;
        for (auto& t : redrawn) {
          const double se_mean = t.sd / std::sqrt(static_cast<double>(t.n));
          const double se_sd = t.sd / std::sqrt(2.0 * (t.n - 1));
          t.mean += se_mean * rng.normal();
          t.sd = std::max(1e-6 * t.sd, t.sd + se_sd * rng.normal());
        }
        Objective replicate = objective_for(std::move(redrawn), options.participants, rng.next());
        replicate.minimise(best, 0.1, options.bootstrap_evaluations);
        std::vector<double> values(k);
        for (unsigned i = 0; i < k; ++i) {
          const auto& p = options.parameters[i];
          values[i] = p.lo + std::clamp(replicate.best_x[i], 0.0, 1.0) * (p.hi - p.lo);
        }
        draws.push_back(values);
      }
      result.interrupted = stopped();
      if (draws.size() >= 2) {
        for (unsigned i = 0; i < k; ++i) {
          double mean = 0.0, ss = 0.0;
          for (const auto& d : draws) mean += d[i];
          mean /= static_cast<double>(draws.size());
          for (const auto& d : draws) ss += (d[i] - mean) * (d[i] - mean);
          result.se[i] = std::sqrt(ss / static_cast<double>(draws.size() - 1));
        }
        result.bootstrap = draws;
        result.se_method = "parametric bootstrap (" + std::to_string(draws.size()) +
                           " refits, each on a redrawn target table and another seed)";
      }
    } else {
      curvature_se(objective, best, result);
    }
  }
  if (options.profile_points > 0 && !stopped()) {
    // Identifiability view: D along each parameter's bounds, the others at the optimum (a slice through it).
    for (unsigned i = 0; i < k && !stopped(); ++i) {
      Profile profile;
      profile.parameter = options.parameters[i].name;
      for (int j = 0; j < options.profile_points; ++j) {
        auto y = best;
        y[i] = static_cast<double>(j) / (options.profile_points - 1);
        const auto& p = options.parameters[i];
        profile.values.push_back(p.lo + y[i] * (p.hi - p.lo));
        profile.distances.push_back(objective.value(y.data()));
      }
      result.profiles.push_back(std::move(profile));
    }
  }
  result.evaluations = evaluations;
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

std::string profiles_csv(const CalibrationResult& result) {
  std::string o = "parameter,value,distance\n";
  for (const auto& p : result.profiles)
    for (std::size_t j = 0; j < p.values.size(); ++j)
      o += p.parameter + "," + num(p.values[j]) + "," + num(p.distances[j]) + "\n";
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
  h += "</tbody>\n</table>\n<p class=\"note\">SE: " + html_escape(result.se_method) + ".</p>\n";
  if (!result.profiles.empty()) {
    h += "<h2>Identifiability: the distance along each parameter</h2>\n<p class=\"note\">D over the parameter's "
         "search bounds with the others held at the optimum (a slice through it; the dot is the fit). A flat "
         "curve: the target table does not identify the parameter.</p>\n";
    for (std::size_t i = 0; i < result.profiles.size(); ++i) {
      const auto& p = result.profiles[i];
      double lo = p.distances.front(), hi = lo;
      for (double d : p.distances) lo = std::min(lo, d), hi = std::max(hi, d);
      lo = std::min(lo, result.distance);
      const double span = hi > lo ? hi - lo : 1.0;
      const double x0 = p.values.front(), x1 = p.values.back();
      const auto px = [&](double v) { return 40.0 + 240.0 * (v - x0) / (x1 - x0); };
      const auto py = [&](double d) { return 130.0 - 110.0 * (d - lo) / span; };
      std::string points;
      for (std::size_t j = 0; j < p.values.size(); ++j)
        points += num(px(p.values[j]), 5) + "," + num(py(p.distances[j]), 5) + " ";
      std::size_t index = i;
      for (std::size_t q = 0; q < result.parameters.size(); ++q)
        if (result.parameters[q].name == p.parameter) index = q;
      h += "<svg width=\"300\" height=\"165\" role=\"img\" aria-label=\"distance along " + html_escape(p.parameter) +
           "\" style=\"margin:4px 8px\"><rect x=\"40\" y=\"15\" width=\"240\" height=\"120\" fill=\"#fafafa\" "
           "stroke=\"#ccc\"/><polyline fill=\"none\" stroke=\"#0072B2\" stroke-width=\"2\" points=\"" +
           points + "\"/><circle cx=\"" + num(px(result.values[index]), 5) + "\" cy=\"" + num(py(result.distance), 5) +
           "\" r=\"4\" fill=\"#D55E00\"/><text x=\"160\" y=\"158\" text-anchor=\"middle\" font-size=\"12\">" +
           html_escape(p.parameter) + " (" + num(x0, 3) + " – " + num(x1, 3) +
           ")</text><text x=\"36\" y=\"22\" "
           "text-anchor=\"end\" font-size=\"10\">" +
           num(hi, 4) +
           "</text><text x=\"36\" y=\"134\" "
           "text-anchor=\"end\" font-size=\"10\">" +
           num(lo, 4) + "</text></svg>\n";
    }
  }
  h += "<h2>Target and simulation</h2>\n<table>\n<thead><tr><th>measure</th><th>strategy</th><th class=\"r\">target "
       "mean ± SD</th><th class=\"r\">n</th><th class=\"r\">simulated mean ± SD</th><th class=\"r\">z (mean)</th>"
       "<th class=\"r\">z (SD)</th></tr></thead>\n<tbody>\n";
  for (const auto& r : result.rows) {
    h += "<tr><td>" + html_escape(r.target.measure) + "</td><td>" + html_escape(r.target.strategy) +
         "</td><td class=\"r\">" + num(r.target.mean, 4) + " ± " + num(r.target.sd, 3) + "</td><td class=\"r\">" +
         std::to_string(r.target.n) + "</td><td class=\"r\">" + num(r.sim_mean, 4) + " ± " + num(r.sim_sd, 3) +
         "</td><td class=\"r\">" + num(r.z_mean, 3) + "</td><td class=\"r\">" + num(r.z_sd, 3) + "</td></tr>\n";
  }
  h += "</tbody>\n</table>\n<p class=\"note\">z (mean) = (simulated − target) / √(SD²/n + SD_sim²/n_sim); z (SD) = "
       "(simulated SD − target SD) / √(SD²/(2(n−1)) + SD_sim²/(2(n_sim−1))): the target's sampling error and the "
       "simulation's. Distance = Σ z².</p>\n";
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
    h += "</tbody>\n</table>\n<p class=\"note\">";
    for (const auto& b : validation) {
      long inside = 0;
      for (const auto& r : b.rows) inside += r.inside;
      h += html_escape(b.population) + ": " + std::to_string(inside) + " of " + std::to_string(b.rows.size()) +
           " rows inside, distance " + num(b.distance, 5) + ". ";
    }
    h += "</p>\n";
  }
  return h + "</body>\n</html>\n";
}

}  // namespace tava::sim

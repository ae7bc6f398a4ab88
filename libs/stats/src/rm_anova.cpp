#include "tava/stats/rm_anova.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "tava/stats/descriptives.hpp"
#include "tava/stats/distributions.hpp"
#include "tava/stats/error.hpp"

namespace tava::stats {

namespace {

constexpr double kRelativeZero = 1e-12;  // below this fraction of the data's scale a residue is rounding
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "'" : ", '") + s + "'";
  return out;
}

// Eigenvalues of a symmetric matrix (row-major, m × m) by cyclic Jacobi rotations.
std::vector<double> symmetric_eigenvalues(std::vector<double> a, std::size_t m) {
  const auto at = [&](std::size_t r, std::size_t c) -> double& { return a[r * m + c]; };
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off = 0.0, diag = 0.0;
    for (std::size_t r = 0; r < m; ++r) {
      diag += at(r, r) * at(r, r);
      for (std::size_t c = r + 1; c < m; ++c) off += at(r, c) * at(r, c);
    }
    if (off <= 1e-30 * diag || off == 0.0) break;
    for (std::size_t p = 0; p < m; ++p) {
      for (std::size_t q = p + 1; q < m; ++q) {
        if (at(p, q) == 0.0) continue;
        const double theta = (at(q, q) - at(p, p)) / (2.0 * at(p, q));
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (std::size_t r = 0; r < m; ++r) {  // columns p, q
          const double arp = at(r, p), arq = at(r, q);
          at(r, p) = c * arp - s * arq;
          at(r, q) = s * arp + c * arq;
        }
        for (std::size_t r = 0; r < m; ++r) {  // rows p, q
          const double apr = at(p, r), aqr = at(q, r);
          at(p, r) = c * apr - s * aqr;
          at(q, r) = s * apr + c * aqr;
        }
      }
    }
  }
  std::vector<double> eig(m);
  for (std::size_t r = 0; r < m; ++r) eig[r] = at(r, r);
  return eig;
}

// Orthonormal (normalized Helmert) contrasts: column c (0 ≤ c < k−1) contrasts levels 0..c with level c+1.
double contrast(std::size_t level, std::size_t c) {
  const double j = static_cast<double>(c + 1);
  const double norm = std::sqrt(j * (j + 1.0));
  if (level <= c) return 1.0 / norm;
  if (level == c + 1) return -j / norm;
  return 0.0;
}

CorrectedTest corrected(const Value& epsilon, const Value& epsilon_raw, const AnovaTable& a) {
  CorrectedTest t;
  t.epsilon = epsilon;
  t.epsilon_raw = epsilon_raw;
  if (epsilon) {
    t.df1 = *epsilon * a.df1;
    t.df2 = *epsilon * a.df2;
    if (a.F) t.p = std::isinf(*a.F) ? 0.0 : f_upper_tail(*a.F, *t.df1, *t.df2);
  } else if (a.F && std::isinf(*a.F)) {
    t.p = 0.0;  // an infinite F has p = 0 whatever the (positive) degrees of freedom
  }
  return t;
}

}  // namespace

LongData to_wide(const CsvTable& table, const LongFormat& format) {
  const std::size_t cs = table.column(format.subject);
  const std::size_t cw = table.column(format.within);
  const std::size_t cv = table.column(format.dv);

  std::vector<std::string> participants, levels;
  std::unordered_map<std::string, std::size_t> participant_index, level_index;
  std::vector<std::size_t> participant_first_row;
  struct Cell {
    std::size_t row;
    std::optional<double> value;
  };
  std::unordered_map<std::size_t, std::unordered_map<std::size_t, Cell>> cells;  // participant → level → cell

  for (std::size_t r = 0; r < table.num_rows(); ++r) {
    const std::string& subject = table.at(r, cs);
    const std::string& level = table.at(r, cw);
    if (subject.empty()) throw DataError(table.where(r, cs) + ": empty participant id");
    if (level.empty()) throw DataError(table.where(r, cw) + ": empty level of '" + format.within + "'");
    auto [pit, p_new] = participant_index.try_emplace(subject, participants.size());
    if (p_new) {
      participants.push_back(subject);
      participant_first_row.push_back(r);
    }
    auto [lit, l_new] = level_index.try_emplace(level, levels.size());
    if (l_new) levels.push_back(level);
    std::optional<double> value;
    if (table.is_missing(r, cv)) {
      if (!format.drop_incomplete) {
        throw DataError(table.where(r, cv) + ": missing value for participant '" + subject + "' at " + format.within +
                        " '" + level + "'; expected a number");
      }
    } else {
      value = table.number(r, cv);
    }
    auto [cit, c_new] = cells[pit->second].try_emplace(lit->second, Cell{r, value});
    if (!c_new) {
      throw DataError(table.where(r) + ": duplicate row for participant '" + subject + "' at " + format.within + " '" +
                      level + "' (first given in row " + std::to_string(table.row_number(cit->second.row)) +
                      "); expected one row per participant and level");
    }
  }

  // Level order: requested levels first, then the others by first appearance.
  std::vector<std::size_t> order;
  for (const auto& name : format.level_order) {
    if (auto it = level_index.find(name);
        it != level_index.end() && std::find(order.begin(), order.end(), it->second) == order.end()) {
      order.push_back(it->second);
    }
  }
  for (std::size_t l = 0; l < levels.size(); ++l) {
    if (std::find(order.begin(), order.end(), l) == order.end()) order.push_back(l);
  }

  if (levels.size() < 2) {
    throw DataError(table.source() + ": column '" + format.within + "' has " + std::to_string(levels.size()) +
                    " level" + (levels.size() == 1 ? " (" + join(levels) + ")" : "") +
                    "; a repeated-measures ANOVA needs at least 2");
  }

  LongData out;
  for (std::size_t l : order) out.data.levels.push_back(levels[l]);
  for (std::size_t p = 0; p < participants.size(); ++p) {
    std::vector<double> row;
    bool complete = true;
    for (std::size_t l : order) {
      auto it = cells[p].find(l);
      if (it == cells[p].end()) {
        if (format.drop_incomplete) {
          complete = false;
          break;
        }
        throw DataError(table.source() + ": participant '" + participants[p] + "' (first seen in row " +
                        std::to_string(table.row_number(participant_first_row[p])) + ") has no row for " +
                        format.within + " '" + levels[l] + "'; every participant needs one row for each of " +
                        join(out.data.levels));
      }
      if (!it->second.value) {
        complete = false;
        break;
      }
      row.push_back(*it->second.value);
    }
    if (!complete) {
      out.dropped.push_back(participants[p]);
      continue;
    }
    out.data.participants.push_back(participants[p]);
    out.data.values.insert(out.data.values.end(), row.begin(), row.end());
  }
  if (out.data.participants.size() < 2) {
    std::string msg = table.source() + ": " + std::to_string(out.data.participants.size()) +
                      " participant(s) with a value at every level of '" + format.within + "'";
    if (!out.dropped.empty()) msg += " (" + std::to_string(out.dropped.size()) + " dropped for missing values)";
    throw DataError(msg + "; a repeated-measures ANOVA needs at least 2");
  }
  return out;
}

constexpr double kLargestValue = 1e100;

void validate(const WideData& data) {
  if (data.k() < 2)
    throw DataError("repeated-measures ANOVA: " + std::to_string(data.k()) + " level(s); need at least 2");
  if (data.n() < 2) {
    throw DataError("repeated-measures ANOVA: " + std::to_string(data.n()) + " participant(s); need at least 2");
  }
  if (data.values.size() != data.n() * data.k()) {
    throw DataError("repeated-measures ANOVA: " + std::to_string(data.values.size()) + " values for " +
                    std::to_string(data.n()) + " participants × " + std::to_string(data.k()) + " levels");
  }
  for (std::size_t i = 0; i < data.n(); ++i) {
    for (std::size_t j = 0; j < data.k(); ++j) {
      if (!std::isfinite(data.value(i, j))) {
        throw DataError("repeated-measures ANOVA: participant '" + data.participants[i] + "' at level '" +
                        data.levels[j] + "' has a non-finite value");
      }
      // Sums of squares of larger values can overflow double (found by fuzz_csv: 1e308 gave F = inf/inf).
      if (std::abs(data.value(i, j)) > kLargestValue) {
        throw DataError("repeated-measures ANOVA: participant '" + data.participants[i] + "' at level '" +
                        data.levels[j] + "' has the value " + std::to_string(data.value(i, j)) +
                        "; values must lie within ±1e100");
      }
    }
  }
}

RmAnovaResult rm_anova(const WideData& data) {
  validate(data);
  const std::size_t n = data.n(), k = data.k(), p = k - 1;
  const double dn = static_cast<double>(n), dk = static_cast<double>(k), dp = static_cast<double>(p);

  const double grand = mean(data.values);
  std::vector<double> row_mean(n), col_mean(k);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> row(data.values.begin() + static_cast<std::ptrdiff_t>(i * k),
                            data.values.begin() + static_cast<std::ptrdiff_t>((i + 1) * k));
    row_mean[i] = mean(row);
  }
  std::vector<std::vector<double>> columns(k, std::vector<double>(n));
  for (std::size_t j = 0; j < k; ++j) {
    for (std::size_t i = 0; i < n; ++i) columns[j][i] = data.value(i, j);
    col_mean[j] = mean(columns[j]);
  }
  double scale = 0.0;
  for (double v : data.values) scale = std::max(scale, std::fabs(v - grand));
  const double tol = kRelativeZero * scale;

  RmAnovaResult res;
  res.n_participants = n;
  res.k_levels = k;
  AnovaTable& a = res.anova;
  a.df1 = dp;
  a.df2 = (dn - 1.0) * dp;

  double max_effect = 0.0, max_subject = 0.0, max_resid = 0.0;
  for (std::size_t j = 0; j < k; ++j) {
    a.ss_effect += (col_mean[j] - grand) * (col_mean[j] - grand);
    max_effect = std::max(max_effect, std::fabs(col_mean[j] - grand));
  }
  a.ss_effect *= dn;
  for (std::size_t i = 0; i < n; ++i) {
    a.ss_subjects += (row_mean[i] - grand) * (row_mean[i] - grand);
    max_subject = std::max(max_subject, std::fabs(row_mean[i] - grand));
  }
  a.ss_subjects *= dk;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < k; ++j) {
      const double e = data.value(i, j) - row_mean[i] - col_mean[j] + grand;
      a.ss_error += e * e;
      max_resid = std::max(max_resid, std::fabs(e));
    }
  }
  if (max_effect <= tol) a.ss_effect = 0.0;
  if (max_subject <= tol) a.ss_subjects = 0.0;
  if (max_resid <= tol) a.ss_error = 0.0;
  a.ms_effect = a.ss_effect / a.df1;
  a.ms_error = a.ss_error / a.df2;
  if (a.ss_error > 0.0) {
    a.F = a.ms_effect / a.ms_error;
  } else if (a.ss_effect > 0.0) {
    a.F = kInf;
  }
  if (a.F) a.p = f_upper_tail(*a.F, a.df1, a.df2);
  if (a.ss_effect + a.ss_error > 0.0) a.partial_eta_squared = a.ss_effect / (a.ss_effect + a.ss_error);
  if (a.ss_effect + a.ss_subjects + a.ss_error > 0.0) {
    a.generalized_eta_squared = a.ss_effect / (a.ss_effect + a.ss_subjects + a.ss_error);
  }

  // Covariance of the orthonormal contrasts, and its eigenvalues.
  std::vector<double> eig(p, 0.0);
  if (a.ss_error > 0.0) {
    std::vector<double> z(n * p);
    std::vector<double> z_mean(p, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < p; ++c) {
        double s = 0.0;
        for (std::size_t j = 0; j < k; ++j) s += contrast(j, c) * (data.value(i, j) - row_mean[i]);
        // Divided by the data's scale: W and the epsilons are ratios of eigenvalues, so they do not change, and
        // the covariance and its eigenvalue iteration stay far from overflow (found by fuzz_csv: 4.6e83).
        z[i * p + c] = s / scale;
      }
    }
    for (std::size_t c = 0; c < p; ++c) {
      for (std::size_t i = 0; i < n; ++i) z_mean[c] += z[i * p + c];
      z_mean[c] /= dn;
    }
    std::vector<double> cov(p * p, 0.0);
    for (std::size_t r = 0; r < p; ++r) {
      for (std::size_t c = r; c < p; ++c) {
        double s = 0.0;
        for (std::size_t i = 0; i < n; ++i) s += (z[i * p + r] - z_mean[r]) * (z[i * p + c] - z_mean[c]);
        cov[r * p + c] = cov[c * p + r] = s / (dn - 1.0);
      }
    }
    eig = symmetric_eigenvalues(cov, p);
    const double largest = *std::max_element(eig.begin(), eig.end());
    for (double& l : eig) {
      if (l <= kRelativeZero * largest) l = 0.0;
    }
  }
  double sum = 0.0, sum_sq = 0.0;
  for (double l : eig) {
    sum += l;
    sum_sq += l * l;
  }

  // Mauchly's test (k ≥ 3).
  if (k >= 3 && sum > 0.0) {
    const double lambda_bar = sum / dp;
    double w = 1.0;
    for (double l : eig) w *= l / lambda_bar;
    w = std::clamp(w, 0.0, 1.0);
    res.mauchly.w = w;
    res.mauchly.df = dp * (dp + 1.0) / 2.0 - 1.0;
    const double factor = dn - 1.0 - (2.0 * dp * dp + dp + 2.0) / (6.0 * dp);
    if (factor > 0.0) {
      if (w == 0.0) {
        res.mauchly.chi_square = kInf;
        res.mauchly.p = 0.0;
      } else {
        res.mauchly.chi_square = std::max(0.0, -factor * std::log(w));
        res.mauchly.p = chi_square_upper_tail(*res.mauchly.chi_square, *res.mauchly.df);
      }
    }
  }

  // Greenhouse-Geisser and Huynh-Feldt.
  Value gg, hf, hf_raw;
  if (k == 2) {
    gg = hf = hf_raw = 1.0;
  } else if (sum > 0.0) {
    gg = std::clamp(sum * sum / (dp * sum_sq), 1.0 / dp, 1.0);
    const double denominator = dp * (dn - 1.0 - dp * *gg);
    if (denominator > 0.0) {
      hf_raw = (dn * dp * *gg - 2.0) / denominator;
      if (*hf_raw > 0.0) hf = std::min(1.0, *hf_raw);
    }
  }
  res.greenhouse_geisser = corrected(gg, gg, a);
  res.huynh_feldt = corrected(hf, hf_raw, a);

  for (std::size_t j = 0; j < k; ++j) {
    const Summary s = summarize(columns[j]);
    res.conditions.push_back({data.levels[j], s.n, s.mean, s.sd, s.se});
  }

  const double comparisons = dk * (dk - 1.0) / 2.0;
  for (std::size_t x = 0; x < k; ++x) {
    for (std::size_t y = x + 1; y < k; ++y) {
      PairwiseComparison c;
      c.a = data.levels[x];
      c.b = data.levels[y];
      c.df = dn - 1.0;
      std::vector<double> d(n);
      for (std::size_t i = 0; i < n; ++i) d[i] = data.value(i, x) - data.value(i, y);
      const double md = mean(d);
      double ss = 0.0, spread = 0.0;
      for (double v : d) {
        ss += (v - md) * (v - md);
        spread = std::max(spread, std::fabs(v - md));
      }
      c.mean_difference = std::fabs(md) <= tol ? 0.0 : md;
      c.sd_difference = spread <= tol ? 0.0 : std::sqrt(ss / (dn - 1.0));
      if (c.sd_difference > 0.0) {
        c.t = c.mean_difference / (c.sd_difference / std::sqrt(dn));
        c.cohens_dz = c.mean_difference / c.sd_difference;
        c.p = t_two_sided(*c.t, c.df);
      } else if (c.mean_difference != 0.0) {
        c.t = c.cohens_dz = c.mean_difference > 0 ? kInf : -kInf;
        c.p = 0.0;
      }
      if (c.p) c.p_bonferroni = std::min(1.0, *c.p * comparisons);

      res.pairwise.push_back(c);
    }
  }
  return res;
}

ReportedTest reported_test(const RmAnovaResult& r) {
  const auto& gg = r.greenhouse_geisser;
  if (r.mauchly.p && *r.mauchly.p < kSphericityAlpha && gg.df1 && gg.df2) return {true, *gg.df1, *gg.df2, gg.p};
  return {false, r.anova.df1, r.anova.df2, r.anova.p};
}

EffectIntervals effect_intervals(const RmAnovaResult& r, const ReportedTest& test) {
  EffectIntervals out;
  if (r.anova.F)
    out.partial_eta_squared = partial_eta_squared_ci(*r.anova.F, test.df1, test.df2, kEtaSquaredConfidence);
  const double root_n = std::sqrt(static_cast<double>(r.n_participants));
  for (const auto& c : r.pairwise) {
    PairwiseIntervals pi;
    const double half_width =
        c.sd_difference > 0.0 ? t_quantile((1.0 + kPairwiseConfidence) / 2.0, c.df) * c.sd_difference / root_n : 0.0;
    pi.mean_difference = {c.mean_difference - half_width, c.mean_difference + half_width};
    if (c.t && std::isfinite(*c.t)) {
      const Interval delta = t_noncentrality_ci(*c.t, c.df, kPairwiseConfidence);
      pi.cohens_dz = Interval{delta.lower / root_n, delta.upper / root_n};
    }
    out.pairwise.push_back(pi);
  }
  return out;
}

}  // namespace tava::stats

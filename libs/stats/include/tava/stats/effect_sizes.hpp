// Confidence intervals of effect sizes by inverting a noncentral distribution in its noncentrality (Steiger
// 2004), the method of R's effectsize 0.8 (F_to_eta2, eta_squared; cohens_d(paired = TRUE)). effectsize finds
// the noncentralities with optim (to about 1e-8); here they are roots to about 1e-14 (TOMS 748).
#pragma once

#include <optional>

namespace tava::stats {

enum class Alternative {
  two_sided,  // [lower, upper] at the level
  greater,    // [lower, maximum]: lower is the two-sided bound at level 2·level − 1 (effectsize's default for η²)
};

struct Interval {
  double lower = 0, upper = 0;
};

// Partial η² = F df1 / (F df1 + df2) and its interval at `confidence` (0 < confidence < 1): the noncentralities
// λ of F(df1, df2, λ) with P(F' ≤ f) = 1 − α/2 (lower) and α/2 (upper), α = 1 − confidence, each turned into
// η² = λ / (λ + df2); a bound whose λ would be negative is 0 (so f ≤ the central F's 1 − α/2 quantile, i.e.
// p ≥ α/2, gives the lower bound 0). df1, df2 > 0 may be fractional (Greenhouse-Geisser). f = +inf: [1, 1].
// Throws std::invalid_argument naming the argument for f < 0 or NaN, df ≤ 0, confidence outside (0, 1).
Interval partial_eta_squared_ci(double f, double df1, double df2, double confidence,
                                Alternative alternative = Alternative::two_sided);

// The two-sided interval of the noncentrality δ of t(df, δ) at `confidence`: P(T ≤ t) = 1 − α/2 (lower) and
// α/2 (upper). Cohen's d_z of n paired differences: t = d_z √n, df = n − 1, d_z's interval δ / √n.
// Throws std::invalid_argument for a non-finite t, df ≤ 0, confidence outside (0, 1).
Interval t_noncentrality_ci(double t, double df, double confidence);

// The p quantile of Student's t(df), 0 < p < 1.
double t_quantile(double p, double df);

}  // namespace tava::stats

#!/usr/bin/env Rscript
# Generates the effect-size fixtures of tava_stats_tests: for each dataset of fixtures/ (the CSVs make_fixtures.R
# wrote) the intervals R's effectsize package gives, in fixtures/<name>.effects.json.
#
#   apt-get install -y r-base-core r-cran-afex r-cran-effectsize   # by hand; R is not needed to run the tests
#   cd tests/stats && Rscript make_effect_fixtures.R               # rewrites fixtures/*.effects.json
#
# Sources of each expected number:
#   partial eta^2 intervals   effectsize::F_to_eta2(F, df1, df2, ci, alternative) on the uncorrected test and on
#                             the Greenhouse-Geisser corrected one (afex's df), at ci 0.90 and 0.95 two-sided
#                             and 0.95 "greater" (effectsize's default); the uncorrected 0.90 interval is checked
#                             to equal effectsize::eta_squared(<afex model>, ci = 0.9, alternative = "two.sided").
#                             effectsize finds the noncentrality with optim (good to ~5e-7 here) on R's pf, whose
#                             noncentral branch stops at an error of 1e-9; so each bound is also given as `exact`:
#                             the root (uniroot, tol 1e-13) of the noncentral F cdf summed as its Poisson mixture
#                             of pbeta terms, = 1 - alpha/2 (alpha/2); ncp / (ncp + df2); 0 when pf(F, df1, df2)
#                             <= the target.
#   pairwise intervals        t.test(a, b, paired = TRUE)$conf.int (95%); effectsize::cohens_d(a, b, paired =
#                             TRUE, ci = 0.95) (d_z), and `exact`: the roots of the noncentral t cdf by numerical
#                             integration (integrate, rel.tol 1e-13: P(T <= t) = E pnorm(t sqrt(X / df) - ncp),
#                             X ~ chi-square(df)) over sqrt(n). R's pt(ncp =) is inaccurate for |ncp| > 37.62 (its
#                             help page says so): effectsize_accurate is false there and the test skips
#                             effectsize's bounds (large_effect_k3_n8: pt is off by 0.005 at ncp = -44).
suppressPackageStartupMessages({
  library(afex)
  library(effectsize)
  library(jsonlite)
})

# P(F' <= f) for F' ~ F(df1, df2, ncp): the Poisson(ncp / 2) mixture of central beta cdfs.
pf_mixture <- function(f, df1, df2, ncp) {
  x <- df1 * f / (df1 * f + df2)
  j <- 0:ceiling(ncp / 2 + 40 * sqrt(ncp / 2 + 1) + 100)
  sum(dpois(j, ncp / 2) * pbeta(x, df1 / 2 + j, df2 / 2))
}

# P(T <= t) for T ~ t(df, ncp).
pt_integral <- function(t, df, ncp) {
  integrate(function(x) pnorm(t * sqrt(x / df) - ncp) * dchisq(x, df), 0, Inf, rel.tol = 1e-13,
            subdivisions = 1000L)$value
}

eta_exact <- function(f, df1, df2, level, alternative) {
  lvl <- if (alternative == "two.sided") level else 2 * level - 1
  a <- 1 - lvl
  bound <- function(target) {
    if (pf(f, df1, df2) <= target) return(0)
    g <- function(l) pf_mixture(f, df1, df2, l) - target
    hi <- max(1, f * df1)
    while (g(hi) > 0) hi <- 2 * hi
    l <- uniroot(g, c(0, hi), tol = 1e-13)$root
    l / (l + df2)
  }
  c(lower = bound(1 - a / 2), upper = if (alternative == "two.sided") bound(a / 2) else 1)
}

dz_exact <- function(t, df, n, level) {
  a <- 1 - level
  bound <- function(target) {
    g <- function(d) pt_integral(t, df, d) - target
    s <- 1 + abs(t)
    uniroot(g, c(t - 10 * s, t + 10 * s), tol = 1e-13)$root
  }
  ncp <- c(lower = bound(1 - a / 2), upper = bound(a / 2))
  list(lower = unname(ncp["lower"]) / sqrt(n), upper = unname(ncp["upper"]) / sqrt(n),
       effectsize_accurate = all(abs(ncp) <= 37.62))
}

names <- sub("\\.csv$", "", list.files("fixtures", pattern = "\\.csv$"))
for (name in names) {
  d <- read.csv(file.path("fixtures", paste0(name, ".csv")), stringsAsFactors = FALSE)
  levels <- unique(d$condition)
  n <- length(unique(d$subject)); k <- length(levels)
  fit <- aov_ez(id = "subject", dv = "y", data = d, within = "condition",
                anova_table = list(correction = "none", es = "pes"))
  s <- summary(fit$Anova, multivariate = FALSE)
  u <- s$univariate.tests
  f <- u["condition", "F value"]; df1 <- u["condition", "num Df"]; df2 <- u["condition", "den Df"]
  tests <- list(none = c(df1, df2))
  if (k > 2) {
    gg <- s$pval.adjustments["condition", "GG eps"]
    tests$greenhouse_geisser <- gg * c(df1, df2)
  }
  settings <- list(list(level = 0.90, alternative = "two.sided"), list(level = 0.95, alternative = "two.sided"),
                   list(level = 0.95, alternative = "greater"))
  eta <- list()
  for (test in names(tests)) {
    df <- tests[[test]]
    for (st in settings) {
      e <- F_to_eta2(f, df[1], df[2], ci = st$level, alternative = st$alternative)
      x <- eta_exact(f, df[1], df[2], st$level, st$alternative)
      eta[[length(eta) + 1]] <- list(test = test, df1 = df[1], df2 = df[2], level = st$level,
                                     alternative = st$alternative, estimate = e$Eta2_partial,
                                     lower = e$CI_low, upper = e$CI_high,
                                     exact = list(lower = unname(x["lower"]), upper = unname(x["upper"])))
    }
  }
  model <- eta_squared(fit, partial = TRUE, ci = 0.9, alternative = "two.sided")
  stopifnot(isTRUE(all.equal(model$CI_low, eta[[1]]$lower, tolerance = 1e-6)),
            isTRUE(all.equal(model$CI_high, eta[[1]]$upper, tolerance = 1e-6)))

  pairs <- combn(k, 2)
  pw <- lapply(seq_len(ncol(pairs)), function(i) {
    la <- levels[pairs[1, i]]; lb <- levels[pairs[2, i]]
    ya <- d$y[d$condition == la][order(d$subject[d$condition == la])]
    yb <- d$y[d$condition == lb][order(d$subject[d$condition == lb])]
    tt <- t.test(ya, yb, paired = TRUE, conf.level = 0.95)
    cd <- cohens_d(ya, yb, paired = TRUE, ci = 0.95)
    x <- dz_exact(unname(tt$statistic), n - 1, n, 0.95)
    list(a = la, b = lb, level = 0.95,
         mean_difference = list(lower = tt$conf.int[1], upper = tt$conf.int[2]),
         cohens_dz = list(estimate = cd$Cohens_d, lower = cd$CI_low, upper = cd$CI_high,
                          effectsize_accurate = x$effectsize_accurate,
                          exact = list(lower = x$lower, upper = x$upper)))
  })
  out <- list(name = name, partial_eta_squared = eta, pairwise = pw, r_version = R.version.string,
              effectsize_version = as.character(packageVersion("effectsize")))
  writeLines(toJSON(out, auto_unbox = TRUE, digits = NA, pretty = TRUE),
             file.path("fixtures", paste0(name, ".effects.json")))
  cat(sprintf("%-30s eta2p = %.4f, 90%% CI [%.4f, %.4f]\n", name, eta[[1]]$estimate, eta[[1]]$lower, eta[[1]]$upper))
}

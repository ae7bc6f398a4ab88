// Golden fixtures generated with R (afex::aov_ez / car, t.test, p.adjust) by make_fixtures.R: each dataset
// is read from its CSV through the library's reader and compared with R's numbers to 1e-6 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tava/stats/csv.hpp"
#include "tava/stats/rm_anova.hpp"

namespace {

using tava::stats::Value;

std::string fixture_dir() {
  const char* dir = std::getenv("TAVA_STATS_FIXTURES");
  return dir ? dir : "tests/stats/fixtures";  // ctest sets the variable; by hand, run from the source root
}

void expect_close(double actual, double expected, const std::string& what) {
  EXPECT_LE(std::fabs(actual - expected), 1e-6 * std::fabs(expected) + 1e-12)
      << what << ": got " << actual << ", R gives " << expected;
}

void expect_close(const Value& actual, const nlohmann::json& expected, const std::string& what) {
  ASSERT_TRUE(actual.has_value()) << what << " is undefined, R gives " << expected;
  expect_close(*actual, expected.get<double>(), what);
}

class RFixture : public ::testing::TestWithParam<const char*> {};

TEST_P(RFixture, MatchesR) {
  const std::string name = GetParam();
  std::ifstream in(fixture_dir() + "/" + name + ".json");
  ASSERT_TRUE(in) << "missing fixture " << name << ".json in " << fixture_dir();
  const auto expected = nlohmann::json::parse(in);
  const auto table = tava::stats::read_csv(fixture_dir() + "/" + name + ".csv");
  const auto wide = tava::stats::to_wide(table, {"subject", "condition", "y", {}, false}).data;
  const auto r = tava::stats::rm_anova(wide);

  EXPECT_EQ(r.n_participants, expected["n_participants"].get<std::size_t>());
  EXPECT_EQ(r.k_levels, expected["k_levels"].get<std::size_t>());
  const auto& a = expected["anova"];
  expect_close(r.anova.F, a["F"], "F");
  expect_close(r.anova.df1, a["df1"].get<double>(), "df1");
  expect_close(r.anova.df2, a["df2"].get<double>(), "df2");
  expect_close(r.anova.p, a["p"], "p");
  expect_close(r.anova.ss_effect, a["ss_effect"].get<double>(), "ss_effect");
  expect_close(r.anova.ss_error, a["ss_error"].get<double>(), "ss_error");
  expect_close(r.anova.ss_subjects, a["ss_subjects"].get<double>(), "ss_subjects");
  expect_close(r.anova.ms_effect, a["ms_effect"].get<double>(), "ms_effect");
  expect_close(r.anova.ms_error, a["ms_error"].get<double>(), "ms_error");
  expect_close(r.anova.partial_eta_squared, a["partial_eta_squared"], "pes");
  expect_close(r.anova.generalized_eta_squared, a["generalized_eta_squared"], "ges");

  if (expected.contains("mauchly")) {
    const auto& m = expected["mauchly"];
    expect_close(r.mauchly.w, m["w"], "Mauchly W");
    expect_close(r.mauchly.chi_square, m["chi_square"], "Mauchly chi-square");
    expect_close(r.mauchly.df, m["df"], "Mauchly df");
    expect_close(r.mauchly.p, m["p"], "Mauchly p");
    const auto& gg = expected["greenhouse_geisser"];
    expect_close(r.greenhouse_geisser.epsilon, gg["epsilon"], "GG epsilon");
    expect_close(r.greenhouse_geisser.df1, gg["df1"], "GG df1");
    expect_close(r.greenhouse_geisser.df2, gg["df2"], "GG df2");
    expect_close(r.greenhouse_geisser.p, gg["p"], "GG p");
    const auto& hf = expected["huynh_feldt"];
    expect_close(r.huynh_feldt.epsilon, hf["epsilon"], "HF epsilon");
    expect_close(r.huynh_feldt.epsilon_raw, hf["epsilon_raw"], "HF epsilon raw");
    expect_close(r.huynh_feldt.df1, hf["df1"], "HF df1");
    expect_close(r.huynh_feldt.df2, hf["df2"], "HF df2");
    expect_close(r.huynh_feldt.p, hf["p"], "HF p");
  } else {
    EXPECT_EQ(r.k_levels, 2u);
    EXPECT_FALSE(r.mauchly.w.has_value());
    EXPECT_FALSE(r.mauchly.p.has_value());
    EXPECT_EQ(r.greenhouse_geisser.epsilon, 1.0);
    EXPECT_EQ(r.huynh_feldt.epsilon, 1.0);
  }

  ASSERT_EQ(r.conditions.size(), expected["conditions"].size());
  for (const auto& c : expected["conditions"]) {
    const auto name_c = c["name"].get<std::string>();
    const auto it =
        std::find_if(r.conditions.begin(), r.conditions.end(), [&](const auto& x) { return x.name == name_c; });
    ASSERT_NE(it, r.conditions.end()) << "condition " << name_c;
    EXPECT_EQ(it->n, c["n"].get<std::size_t>());
    expect_close(it->mean, c["mean"].get<double>(), name_c + " mean");
    expect_close(it->sd, c["sd"].get<double>(), name_c + " sd");
    expect_close(it->se, c["se"].get<double>(), name_c + " se");
  }

  ASSERT_EQ(r.pairwise.size(), expected["pairwise"].size());
  for (const auto& e : expected["pairwise"]) {
    const auto ea = e["a"].get<std::string>(), eb = e["b"].get<std::string>();
    const auto it = std::find_if(r.pairwise.begin(), r.pairwise.end(),
                                 [&](const auto& x) { return (x.a == ea && x.b == eb) || (x.a == eb && x.b == ea); });
    ASSERT_NE(it, r.pairwise.end()) << ea << " vs " << eb;
    const double sign = it->a == ea ? 1.0 : -1.0;  // our pair may be in the other order
    const std::string what = ea + " - " + eb;
    expect_close(sign * it->mean_difference, e["mean_difference"].get<double>(), what + " mean difference");
    expect_close(it->sd_difference, e["sd_difference"].get<double>(), what + " sd");
    ASSERT_TRUE(it->t.has_value());
    expect_close(sign * *it->t, e["t"].get<double>(), what + " t");
    expect_close(it->df, e["df"].get<double>(), what + " df");
    expect_close(it->p, e["p"], what + " p");
    expect_close(it->p_bonferroni, e["p_bonferroni"], what + " p Bonferroni");
    ASSERT_TRUE(it->cohens_dz.has_value());
    expect_close(sign * *it->cohens_dz, e["cohens_dz"].get<double>(), what + " dz");
  }
}

// The datasets of make_fixtures.R (listed, not globbed, so that a missing file fails).
INSTANTIATE_TEST_SUITE_P(R, RFixture,
                         ::testing::Values("spherical_k3_n24", "spherical_k4_n20", "nonspherical_k3_n24",
                                           "nonspherical_k4_n12", "nonspherical_k5_n16_shuffled", "k2_n10", "k2_n3",
                                           "small_n3_k3", "small_n4_k4", "ties_likert_k3_n15", "null_k3_n30",
                                           "large_effect_k3_n8", "ucla_spss_k3_n5"));

}  // namespace

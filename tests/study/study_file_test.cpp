// The study file (libs/study study.hpp): a study round-trips through TOML, the testbed's operational keys stay
// out of the stored definition, and errors name the key.
#include <gtest/gtest.h>

#include <string>

#include "tava/core/error.hpp"
#include "tava/study/study.hpp"

namespace {

using namespace tava;

// The message of the error a study file's text gives ("no error" when it parses).
std::string message(const std::string& text) {
  try {
    study::parse_study(text, "bad.toml");
  } catch (const InvalidInput& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}

TEST(StudyFile, RoundTripsThroughToml) {
  study::Study s = study::preset("exp1");
  s.sites = 12;
  s.model.kappa = 0.35;
  s.population.health_weight = study::Distribution::beta(0.6, 5.0);
  const study::Study back = study::parse_study(study::to_toml(s), "roundtrip.toml");
  EXPECT_EQ(back.sites, 12);
  EXPECT_EQ(back.model.kappa, 0.35);
  EXPECT_EQ(back.prior, "informed");
  EXPECT_EQ(back.population.health_weight.a, 0.6);
  EXPECT_EQ(study::to_toml(back), study::to_toml(s));
}

// The operational keys of [testbed] (the server's cap and the fast-answer threshold) round-trip, are range
// checked, and are left out of the definition the server stores (so a running study may change them).
TEST(StudyFile, OperationalTestbedKeysRoundTripAndStayOutOfTheStoredDefinition) {
  study::Study s = study::preset("exp2");
  EXPECT_EQ(s.testbed.max_participants, 1000);
  EXPECT_EQ(s.testbed.fast_answer_ms, 500);
  EXPECT_EQ(s.testbed.flag_hidden_s, 60.0);
  const study::Study back = study::parse_study(
      "base = \"exp2\"\n[testbed]\nmax_participants = 40\nfast_answer_ms = 0\nflag_hidden_s = 12.5\n", "ops.toml");
  EXPECT_EQ(back.testbed.flag_hidden_s, 12.5);
  EXPECT_EQ(study::parse_study(study::to_toml(back), "again.toml").testbed.flag_hidden_s, 12.5);
  EXPECT_EQ(back.testbed.max_participants, 40);
  EXPECT_EQ(back.testbed.fast_answer_ms, 0);
  EXPECT_EQ(study::parse_study(study::to_toml(back), "again.toml").testbed.max_participants, 40);
  EXPECT_NE(study::to_toml(back).find("max_participants = 40"), std::string::npos);
  const std::string definition = study::to_toml(back, false);
  EXPECT_EQ(definition.find("max_participants"), std::string::npos);
  EXPECT_EQ(definition.find("fast_answer_ms"), std::string::npos);
  EXPECT_EQ(definition.find("flag_hidden_s"), std::string::npos);
  EXPECT_EQ(definition, study::to_toml(s, false)) << "the cap and the threshold do not change the definition";
  for (const char* bad : {"max_participants = 0", "max_participants = 1000001", "fast_answer_ms = -1",
                          "max_participants = \"many\"", "flag_hidden_s = -1", "flag_hidden_s = 86401"}) {
    EXPECT_THROW(study::parse_study(std::string("[testbed]\n") + bad + "\n", "bad.toml"), InvalidInput) << bad;
  }
}

// [testbed] timeout_min (issue 25): default 90, fractional minutes, range checked naming the key, value and range;
// screened_out_code like completion_code; neither changes the stored definition.
TEST(StudyFile, TimeoutAndScreenedOutCodeAreOperationalKeys) {
  const study::Study s = study::preset("exp2");
  EXPECT_EQ(s.testbed.timeout_min, 90.0);
  const study::Study back =
      study::parse_study("base = \"exp2\"\n[testbed]\ntimeout_min = 0.05\nscreened_out_code = \"SCR-1\"\n", "ops.toml");
  EXPECT_EQ(back.testbed.timeout_min, 0.05);
  EXPECT_EQ(back.testbed.screened_out_code, "SCR-1");
  const study::Study again = study::parse_study(study::to_toml(back), "again.toml");
  EXPECT_EQ(again.testbed.timeout_min, 0.05);
  EXPECT_EQ(again.testbed.screened_out_code, "SCR-1");
  EXPECT_EQ(study::to_toml(back, false), study::to_toml(s, false));
  for (const char* bad : {"timeout_min = 0", "timeout_min = -1", "timeout_min = 10081"}) {
    const std::string m = message(std::string("[testbed]\n") + bad + "\n");
    EXPECT_NE(m.find("testbed.timeout_min"), std::string::npos) << m;
    EXPECT_NE(m.find("[0.01, 10080]"), std::string::npos) << m;
  }
  EXPECT_NE(message("[testbed]\nscreened_out_code = \"a b\"\n").find("testbed.screened_out_code"), std::string::npos);
}

TEST(StudyFile, ErrorsNameTheKey) {
  EXPECT_NE(message("[model]\nkapa = 0.3\n").find("unknown key 'model.kapa'"), std::string::npos);
  EXPECT_NE(message("[model]\ngamma = 1.5\n").find("model.gamma: 1.5 is outside [0, 1]"), std::string::npos);
  EXPECT_NE(message("sites = \"forty\"\n").find("sites: must be an integer"), std::string::npos);
  EXPECT_NE(message("[robot]\nstrategies = [\"psychic\"]\n").find("'psychic' is not one of"), std::string::npos);
  EXPECT_NE(message("sites = [\n").find("bad.toml:"), std::string::npos);
  EXPECT_NE(message("[layout]\nseeds = [1, 2]\n").find("layout.seeds: has 2 seeds, needs one per mission (3)"),
            std::string::npos);
}

}  // namespace

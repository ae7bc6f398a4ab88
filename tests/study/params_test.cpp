// The study-file parameter descriptors (libs/study params.hpp): every descriptor round-trips through the
// study file, out-of-range values are exit-2 errors naming the key, the value and the range, the writer writes
// exactly the described keys, and the core's validation accepts exactly the ranges the study file does.
#include "tava/study/params.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tava/core/error.hpp"
#include "tava/study/study.hpp"

namespace {

using namespace tava;
using namespace tava::study;

// A study file that sets one key.
std::string one_key(const Param& p, const std::string& value) {
  std::string text = p.section.empty() ? "" : "[" + std::string(p.section) + "]\n";
  return text + std::string(p.key) + " = " + value + "\n";
}

std::string error_of(const std::string& toml) {
  try {
    parse_study(toml, "params.toml");
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.exit_code(), 2);
    return e.what();
  }
  return "no error";
}

// Write → read → equal, and the file written again is the same text.
void expect_round_trip(const Study& s, const Param& p, const std::string& what) {
  const std::string text = to_toml(s);
  const Study back = parse_study(text, "roundtrip.toml");
  EXPECT_EQ(param_text(p, back), param_text(p, s)) << p.path() << " = " << what;
  EXPECT_EQ(to_toml(back), text) << p.path() << " = " << what;
}

std::vector<double> inside(Range r) {
  return {r.lo, r.hi, r.lo + (r.hi - r.lo) / 3.0};
}
std::vector<double> outside(Range r) {
  return {r.lo - std::max(1.0, std::abs(r.lo)), r.hi + std::max(1.0, std::abs(r.hi))};
}

TEST(StudyParams, EveryDescriptorRoundTrips) {
  int checked = 0;
  for (const Param& p : study_params()) {
    Study s = preset("exp2");
    if (const auto* n = std::get_if<NumberParam>(&p.value)) {
      for (double v : inside(n->range)) {
        n->ref(s) = v;
        expect_round_trip(s, p, format_value(v));
        EXPECT_EQ(n->cref(parse_study(to_toml(s), "x.toml")), v) << p.path();
      }
    } else if (const auto* i = std::get_if<IntegerParam>(&p.value)) {
      for (long v : {i->lo, i->hi, i->lo + (i->hi - i->lo) / 3}) {
        i->ref(s) = static_cast<int>(v);
        expect_round_trip(s, p, std::to_string(v));
        EXPECT_EQ(i->cref(parse_study(to_toml(s), "x.toml")), v) << p.path();
      }
    } else if (const auto* t = std::get_if<TextParam>(&p.value)) {
      bool changed = false;
      for (const std::string v : {"https://example.org/done?a=1 \"quoted\" \\ back\ttab\nline", "informed", "reject"}) {
        if (v == t->cref(s) || (t->problem != nullptr && !t->problem(v).empty())) continue;
        t->ref(s) = v;
        expect_round_trip(s, p, v);
        EXPECT_EQ(t->cref(parse_study(to_toml(s), "x.toml")), v) << p.path();
        changed = true;
        break;
      }
      if (p.path() != "model.trust_prior") {
        EXPECT_TRUE(changed) << p.path() << ": no other accepted value tried";
      }
    } else if (const auto* f = std::get_if<FlagParam>(&p.value)) {
      f->ref(s) = !f->cref(s);
      expect_round_trip(s, p, "toggled");
      EXPECT_EQ(f->cref(parse_study(to_toml(s), "x.toml")), f->cref(s)) << p.path();
    } else if (const auto* c = std::get_if<ChoiceParam>(&p.value)) {
      for (std::string_view name : c->names) {
        ASSERT_TRUE(c->set(s, std::string(name))) << p.path() << " = " << name;
        expect_round_trip(s, p, std::string(name));
        EXPECT_EQ(c->get(parse_study(to_toml(s), "x.toml")), name) << p.path();
      }
    } else {
      continue;  // lists and tables: StudyFile.* in sim_test.cpp
    }
    ++checked;
  }
  EXPECT_GE(checked, 40);
}

TEST(StudyParams, OutOfRangeIsAnExit2ErrorNamingTheKeyTheValueAndTheRange) {
  for (const Param& p : study_params()) {
    if (const auto* n = std::get_if<NumberParam>(&p.value)) {
      const std::string range = "[" + format_value(n->range.lo) + ", " + format_value(n->range.hi) + "]";
      for (double v : outside(n->range)) {
        const std::string expected = p.path() + ": " + format_value(v) + " is outside " + range;
        EXPECT_NE(error_of(one_key(p, format_value(v))).find(expected), std::string::npos)
            << expected << "\ngot: " << error_of(one_key(p, format_value(v)));
        Study s = preset("exp2");  // a study built in code fails the same way
        n->ref(s) = v;
        try {
          s.validate();
          ADD_FAILURE() << p.path() << " = " << v << " passed Study::validate";
        } catch (const InvalidInput& e) {
          EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
        }
      }
    } else if (const auto* i = std::get_if<IntegerParam>(&p.value)) {
      const std::string range = "[" + std::to_string(i->lo) + ", " + std::to_string(i->hi) + "]";
      for (long v : {i->lo - 1, i->hi + 1}) {
        const std::string expected = p.path() + ": " + std::to_string(v) + " is outside " + range;
        EXPECT_NE(error_of(one_key(p, std::to_string(v))).find(expected), std::string::npos)
            << expected << "\ngot: " << error_of(one_key(p, std::to_string(v)));
        Study s = preset("exp2");
        i->ref(s) = static_cast<int>(v);
        EXPECT_THROW(s.validate(), InvalidInput) << p.path();
      }
    } else if (std::holds_alternative<ChoiceParam>(p.value)) {
      EXPECT_NE(error_of(one_key(p, "\"psychic\"")).find(p.path() + ": 'psychic' is not one of"), std::string::npos)
          << p.path();
    }
  }
}

// The keys to_toml writes are exactly the described ones, in the table's order.
TEST(StudyParams, TheWriterWritesExactlyTheDescribedKeys) {
  std::vector<std::string> expected;
  for (const Param& p : study_params()) {
    // population.weights: written only when given (below); Stored::if_set keys only when not the default
    // (tests/sim calibrate_test.cpp, ModelFamily).
    if (p.path() != "population.weights" && p.stored != Stored::if_set) expected.push_back(p.path());
  }
  for (const char* name : {"exp1", "exp2"}) {
    Study s = preset(name);
    s.testbed.comprehension.clear();  // so that comprehension is written as a key (`comprehension = []`)
    std::istringstream in(to_toml(s));
    std::vector<std::string> written;
    std::string line, section;
    while (std::getline(in, line)) {
      if (line.rfind("[[questionnaire", 0) == 0) break;  // the questionnaires: questionnaire_test.cpp
      if (line.rfind("[", 0) == 0) {
        section = line.substr(1, line.find(']') - 1);
        continue;
      }
      const auto eq = line.find(" = ");
      if (eq == std::string::npos || line.empty() || line[0] == ' ' || line[0] == '#' || line[0] == '"') continue;
      const std::string key = line.substr(0, eq);
      if (key == "base") continue;
      written.push_back(section.empty() ? key : section + "." + key);
    }
    EXPECT_EQ(written, expected) << name;
  }
  Study s = preset("exp2");
  s.population.weights = WeightsDistribution{{0.5, 0.5}, 4.0};
  EXPECT_NE(to_toml(s).find("\nweights = { distribution = \"dirichlet\", mean = [0.5, 0.5], concentration = 4.0 }"),
            std::string::npos);
}

// max_evaluations can be set; the definition `tava serve` stores holds it only when it is not the default, so
// the stored definitions of exp1 and exp2 (and of every study file written before the key existed) stay the same.
TEST(StudyParams, MaxEvaluationsIsSettableAndStoredOnlyWhenChanged) {
  const Study exp2 = preset("exp2");
  EXPECT_NE(to_toml(exp2).find("\nmax_evaluations = 5000 "), std::string::npos);
  EXPECT_EQ(to_toml(exp2, false).find("max_evaluations"), std::string::npos);
  const Study set = parse_study("[model]\nmax_evaluations = 120\n", "cap.toml");
  EXPECT_EQ(set.model.trust.max_evaluations, 120);
  EXPECT_NE(to_toml(set, false).find("\nmax_evaluations = 120 "), std::string::npos);
  EXPECT_EQ(parse_study(to_toml(set, false), "stored.toml").model.trust.max_evaluations, 120);
  EXPECT_NE(error_of("[model]\nmax_evaluations = 0\n").find("model.max_evaluations: 0 is outside [1, 1000000]"),
            std::string::npos);
}

// [testbed] devices: "any" (the default) or "desktop"; operational, so the stored definition never holds it.
TEST(StudyParams, DevicesIsAnyOrDesktopAndStaysOutOfTheStoredDefinition) {
  EXPECT_EQ(preset("exp2").testbed.devices, Devices::any);
  const Study desktop = parse_study("[testbed]\ndevices = \"desktop\"\n", "desktop.toml");
  EXPECT_EQ(desktop.testbed.devices, Devices::desktop);
  EXPECT_EQ(to_string(desktop.testbed.devices), "desktop");
  EXPECT_NE(to_toml(desktop).find("\ndevices = \"desktop\" "), std::string::npos);
  EXPECT_EQ(parse_study(to_toml(desktop), "again.toml").testbed.devices, Devices::desktop);
  EXPECT_EQ(to_toml(desktop, false), to_toml(preset("exp2"), false)) << "devices changes no participant's agent";
  EXPECT_NE(error_of("[testbed]\ndevices = \"phone\"\n").find("testbed.devices: 'phone' is not one of"),
            std::string::npos)
      << error_of("[testbed]\ndevices = \"phone\"\n");
  EXPECT_NE(error_of("[testbed]\ndevices = 1\n").find("testbed.devices"), std::string::npos);
}

// The definition `tava serve` stores and compares at start, byte for byte (tests/study/golden/*.definition.toml),
// so existing databases still open. It changed once, when the questionnaires moved into the study file (the
// presets gained the paper's pre-experiment battery): a database of an earlier exp1/exp2 is refused at start
// with "give the changed study a new name" rather than mixing participants of two batteries.
TEST(StudyParams, TheStoredDefinitionsOfThePresetsStayTheSame) {
  for (const char* name : {"exp1", "exp2"}) {
    std::ifstream in(std::string(TAVA_STUDY_TESTS_DIR) + "/golden/" + name + ".definition.toml", std::ios::binary);
    ASSERT_TRUE(in) << name;
    const std::string golden((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(to_toml(preset(name), false), golden) << name;
  }
}

// ModelConfig::validate() (core: every Session) accepts exactly the ranges of the [model] descriptors.
TEST(StudyParams, CoreValidationAgreesWithTheDescriptors) {
  int checked = 0;
  for (const Param& p : study_params()) {
    if (p.section != "model" || p.key == "health_cost" || p.key == "time_cost") continue;  // costs: the scenario's
    if (const auto* n = std::get_if<NumberParam>(&p.value)) {
      for (double v : inside(n->range)) {
        Study s;
        n->ref(s) = v;
        EXPECT_NO_THROW(s.model.validate()) << p.path() << " = " << v;
      }
      for (double v : outside(n->range)) {
        Study s;
        n->ref(s) = v;
        EXPECT_THROW(s.model.validate(), InvalidInput) << p.path() << " = " << v;
      }
      ++checked;
    } else if (const auto* i = std::get_if<IntegerParam>(&p.value)) {
      for (long v : {i->lo, i->hi}) {
        Study s;
        i->ref(s) = static_cast<int>(v);
        EXPECT_NO_THROW(s.model.validate()) << p.path() << " = " << v;
      }
      for (long v : {i->lo - 1, i->hi + 1}) {
        Study s;
        i->ref(s) = static_cast<int>(v);
        EXPECT_THROW(s.model.validate(), InvalidInput) << p.path() << " = " << v;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked,
            13);  // kappa, gamma, grid_step, 4 bounds, floor, ceiling, initial v_s, v_f, tolerance, max_evaluations
}

}  // namespace

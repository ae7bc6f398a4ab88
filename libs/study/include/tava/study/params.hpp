// The parameters of a study file, each described once: key path in the TOML, the member of `Study` it sets
// (a chain of pointers-to-member), type, accepted range, and the comment the study file carries. The TOML
// reader (parse_study), the writer (to_toml: `tava simulate --print-study`, study.toml of output folders,
// the definition `tava serve` stores) and Study::validate() are all driven by this one table, in its order.
// Defaults are the member initialisers of the structs (ModelConfig, TrustFitOptions, … : model.md's), which
// `Study{}` holds; a descriptor does not restate them.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "tava/core/config.hpp"
#include "tava/study/study.hpp"

namespace tava::study {

// The member Study.*P1.*P2… as a function, for const and non-const studies alike.
template <auto... Path>
struct Member {
  static auto& get(Study& s) { return (s.*....*Path); }
  static const auto& get(const Study& s) { return (s.*....*Path); }
};

struct NumberParam {  // a TOML float (an integer is accepted), [range.lo, range.hi]
  double& (*ref)(Study&);
  const double& (*cref)(const Study&);
  Range range;
};
struct IntegerParam {  // a TOML integer in [lo, hi]
  int& (*ref)(Study&);
  const int& (*cref)(const Study&);
  long lo, hi;
};
struct TextParam {  // a TOML string; `problem` returns what is wrong with a value ("" = fine), or is null
  std::string& (*ref)(Study&);
  const std::string& (*cref)(const Study&);
  std::string (*problem)(const std::string&) = nullptr;
  // A participant-facing text (the consent, the instructions, the debrief, who runs the study): a changed one
  // is a new version of the study (versions.hpp), every other stored key is its design.
  bool shown = false;
};
struct FlagParam {  // true or false
  bool& (*ref)(Study&);
  const bool& (*cref)(const Study&);
};
struct ChoiceParam {  // an enumeration spelled as one of `names`
  std::string (*get)(const Study&);
  bool (*set)(Study&, const std::string&);  // false: not a name
  std::span<const std::string_view> names;
};
// A distribution table, e.g. { distribution = "beta", mean = 0.8, concentration = 10 } (docs/population.md):
// one of `kinds`, whose draws must lie in `values` (a constant's value, a uniform's low and high; the mean
// `tava calibrate` fits).
struct DistributionParam {
  Distribution& (*ref)(Study&);
  const Distribution& (*cref)(const Study&);
  std::span<const Distribution::Kind> kinds;
  Range values;
  std::string_view what;  // what a draw is, for messages: "a weight in [0, 1]"
};
// Keys whose value is not a scalar (lists, tables); study_toml.cpp reads and writes each by its name.
enum class Structured { layout_seeds, strategies, latin_square, population_weights, comprehension };

// Whether a key is part of the definition `tava serve` stores and compares at start (to_toml(s, false)).
enum class Stored {
  always,
  unless_default,  // keys added after definitions were first stored: written there only when not the default,
                   // so the stored text of every earlier study stays the same
  never,           // operational keys: they change no participant's agent
  if_set,          // written (in every output) only when not the default: the participant model family's keys,
                   // so that the files of a population without them keep their bytes
};

struct Param {
  std::string_view section;  // the TOML table: "" (top level), "model", "world", …
  std::string_view key;
  std::variant<NumberParam, IntegerParam, TextParam, FlagParam, ChoiceParam, DistributionParam, Structured> value;
  int pad = 0;                    // spaces between the value and "# comment" (as study files have always been written)
  std::string_view comment = "";  // "" = none
  Stored stored = Stored::always;
  // Calibratable by `tava calibrate --fit <path>` within these default search bounds (docs/population.md §4): a
  // number, or a distribution by its mean (a beta keeps its concentration, anything else becomes a constant).
  std::optional<Range> search = std::nullopt;

  [[nodiscard]] std::string path() const {
    return section.empty() ? std::string(key) : std::string(section) + "." + std::string(key);
  }
};

// The tables of a study file, in file order, with the comment of their header line.
struct Section {
  std::string_view name;
  std::string_view comment;
};
std::span<const Section> study_sections();
// Every key of a study file, in file order (except `base`, the preset the file starts from).
std::span<const Param> study_params();
// Keys of the paper's task only ([model] health_cost, time_cost, [world], the [testbed] waits,
// population.health_weight): a study with [[objective]] tables may not give them, and its file leaves them out.
bool paper_task_key(const Param& param);
// "" when `param` takes part in `study`, else why not (a paper's-task key in a study with [[objective]] tables;
// population.health_weight where population.weights draws the weights).
std::string unused_reason(const Param& param, const Study& study);

// The value as the study file writes it (e.g. `0.05`, `40`, `"brd"`, `[101, 102, 103]`).
std::string param_text(const Param& param, const Study& study);
// Throws InvalidInput "<path>: <value> is outside [lo, hi]" (or what else is wrong) for a scalar parameter.
void validate_param(const Param& param, const Study& study);

}  // namespace tava::study

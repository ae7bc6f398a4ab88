// Fuzz target: the study-file parser, tava::study::parse_study (TOML via toml++, unknown keys are errors).
// tava::InvalidInput is the documented answer to bad input; anything else escaping, a sanitizer report, a leak
// or a hang is a bug. Property checked on every accepted file: to_toml() of the parsed study parses again into
// a study that prints the same (the file `tava simulate --print-study` writes must load).
#include "tava/study/study.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tava/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  tava::study::Study study;
  try {
    study = tava::study::parse_study(text, "fuzz.toml");
  } catch (const tava::InvalidInput&) {
    return 0;
  }
  const std::string printed = tava::study::to_toml(study);
  std::string reprinted;
  try {
    reprinted = tava::study::to_toml(tava::study::parse_study(printed, "printed.toml"));
  } catch (const tava::InvalidInput& e) {
    std::fprintf(stderr, "to_toml output of an accepted study does not parse: %s\n--- printed:\n%s\n", e.what(),
                 printed.c_str());
    std::abort();
  }
  if (reprinted != printed) {
    std::fprintf(stderr, "to_toml is not stable: printed\n%s\n--- reprinted\n%s\n", printed.c_str(), reprinted.c_str());
    std::abort();
  }
  return 0;
}

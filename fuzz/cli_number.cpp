// Fuzz target: the CLI's strict value parsers, tava::cli::parse_number and parse_integer (apps/tava/cli.cpp).
// Input: one byte choosing the range, then the option's text. InvalidInput is the documented answer to a bad
// value. Properties checked on every accepted value: it lies in [lo, hi], a number is finite, and the text
// printed back by std::to_chars parses to the same value.
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "cli.hpp"
#include "tava/core/error.hpp"

namespace {

[[noreturn]] void fail(const char* what, const std::string& text) {
  std::fprintf(stderr, "%s: '%s'\n", what, text.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  struct Range {
    double lo, hi;
  };
  static constexpr Range number_ranges[] = {
      {0.0, 1.0}, {0.0, 1e6}, {1e-4, 1.0}, {-std::numeric_limits<double>::max(), std::numeric_limits<double>::max()}};
  struct IntRange {
    long lo, hi;
  };
  static constexpr IntRange integer_ranges[] = {
      {1, 10000}, {0, 1L << 53}, {std::numeric_limits<long>::min(), std::numeric_limits<long>::max()}, {-5, 5}};
  const unsigned choice = data[0];
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);

  const Range r = number_ranges[choice % 4];
  try {
    const double v = tava::cli::parse_number("--x", text, r.lo, r.hi);
    if (!std::isfinite(v) || v < r.lo || v > r.hi) fail("parse_number accepted a value outside its range", text);
    char buffer[64];
    const auto printed = std::to_chars(buffer, buffer + sizeof buffer, v);
    if (tava::cli::parse_number("--x", std::string(buffer, printed.ptr), r.lo, r.hi) != v) {
      fail("parse_number does not read back its shortest form", text);
    }
  } catch (const tava::InvalidInput&) {
  }

  const IntRange ir = integer_ranges[(choice / 4) % 4];
  try {
    const long v = tava::cli::parse_integer("--n", text, ir.lo, ir.hi);
    if (v < ir.lo || v > ir.hi) fail("parse_integer accepted a value outside its range", text);
    if (tava::cli::parse_integer("--n", std::to_string(v), ir.lo, ir.hi) != v) {
      fail("parse_integer does not read back std::to_string", text);
    }
  } catch (const tava::InvalidInput&) {
  }
  return 0;
}

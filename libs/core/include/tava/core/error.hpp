// Error root of tava. Every error the libraries throw derives from tava::Error and carries the exit code
// the CLI returns for it; the CLI and the server map errors in exactly one place each.
#pragma once

#include <stdexcept>
#include <string>

namespace tava {

// The exit codes of `tava` (sysexits.h where one fits). Every tava::Error carries one; main.cpp returns it.
enum class ExitCode : int {
  ok = 0,
  failure = 1,       // the command ran but its check failed (e.g. `tava loadtest` saw errors)
  bad_input = 2,     // InvalidInput: a value out of range, a malformed file, an inconsistent configuration
  state = 3,         // StateError: a call in the wrong state
  unavailable = 69,  // EX_UNAVAILABLE: a service needed is not there (e.g. `tava loadtest`: no server answers)
  software = 70,     // EX_SOFTWARE: an internal error (a bug)
  io = 74,           // EX_IOERR: a file, folder, socket or database could not be read or written
};

class Error : public std::runtime_error {
 public:
  Error(const std::string& message, ExitCode exit_code)
      : std::runtime_error(message), exit_code_(static_cast<int>(exit_code)) {}
  // The literal form, for the callers not yet moved to ExitCode (libs/server).
  Error(const std::string& message, int exit_code) : std::runtime_error(message), exit_code_(exit_code) {}
  [[nodiscard]] int exit_code() const noexcept { return exit_code_; }

 private:
  int exit_code_;
};

// Bad input from a user: a value out of range, a malformed list, an inconsistent configuration.
// The message names what was wrong, the offending value and the accepted range. ExitCode::bad_input (2).
class InvalidInput : public Error {
 public:
  explicit InvalidInput(const std::string& message) : Error(message, ExitCode::bad_input) {}
};

// A call made in the wrong state (e.g. submit() before prompt()). A programming or protocol error.
// ExitCode::state (3).
class StateError : public Error {
 public:
  explicit StateError(const std::string& message) : Error(message, ExitCode::state) {}
};

// A file, folder, socket or database that could not be read or written. ExitCode::io (74).
class IoError : public Error {
 public:
  explicit IoError(const std::string& message) : Error(message, ExitCode::io) {}
};

// An accepted closed range [lo, hi] of a parameter.
struct Range {
  double lo, hi;
};

// Formats a number for error messages: shortest round-trip form, "nan"/"inf" spelled out.
std::string format_value(double value);

// Throws InvalidInput "<what>: <value> is outside [lo, hi]" unless lo <= value <= hi (NaN fails).
void require_in_range(const std::string& what, double value, double lo, double hi);
inline void require_in_range(const std::string& what, double value, Range range) {
  require_in_range(what, value, range.lo, range.hi);
}

}  // namespace tava

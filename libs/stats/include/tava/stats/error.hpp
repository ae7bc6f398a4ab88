// Errors of tava::stats: bad data is bad input (tava::InvalidInput, exit 2), so the CLI and the server report it
// as they report any other (no call site translates it).
#pragma once

#include <string>

#include "tava/core/error.hpp"

namespace tava::stats {

// Bad data: malformed CSV, a missing column, a non-numeric value, an incomplete or duplicated design cell,
// too few participants or levels. The message names the file, row and column or the participant.
class DataError : public InvalidInput {
 public:
  explicit DataError(const std::string& message) : InvalidInput(message) {}
};

}  // namespace tava::stats

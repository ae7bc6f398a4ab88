// [preregistration] of a study file: read and written by study.cpp's reader and writer.
#pragma once

#include <string>

#include "tava/study/preregistration.hpp"
#include "toml_io.hpp"

namespace tava::study {

// Reads [preregistration] and its [[preregistration.hypothesis]] tables (empty when absent); InvalidInput naming
// the key. The strategies of a contrast are checked by Study::validate's caller (tava preregister).
Preregistration read_preregistration(toml_io::TableReader& top);
// The table as read_preregistration reads it back; "" when empty (so the files of studies without one keep
// their bytes).
std::string preregistration_toml(const Preregistration& p);

}  // namespace tava::study

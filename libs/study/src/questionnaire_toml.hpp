// [[questionnaire]] tables of a study file: read and written by study.cpp's reader and writer.
#pragma once

#include <string>

#include "tava/study/questionnaire.hpp"
#include "toml_io.hpp"

namespace tava::study {

// One [[questionnaire]] table (with its [[questionnaire.item]] and [[questionnaire.score]] tables); throws
// InvalidInput naming the key. Not validated (Questionnaire::validate).
Questionnaire read_questionnaire(toml_io::TableReader& table);
// The questionnaire as the [[questionnaire]] tables that read_questionnaire reads back.
std::string questionnaire_toml(const Questionnaire& q);

}  // namespace tava::study

// Versions of a study (issue 25): a study's definition is its design — every key the server stores
// (to_toml(study, false)) — and its participant-facing texts — the [testbed] texts marked `shown` in the parameter
// table (params.hpp), the comprehension questions, and the wording of the questionnaires (titles, intros,
// sources, item texts and anchors). A definition that differs from the stored one in texts only is the next
// version; one whose design differs is refused, naming the keys.
#pragma once

#include <string>
#include <vector>

#include "tava/study/study.hpp"

namespace tava::study {

struct StudyDifferences {
  std::vector<std::string> design;  // key paths ("model.kappa", "questionnaire.muir", "objectives and actions")
  std::vector<std::string> texts;   // key paths of participant-facing texts ("testbed.consent_text", …)
  [[nodiscard]] bool any() const { return !design.empty() || !texts.empty(); }
};

// What differs from `stored` in `current`, in file order. Operational keys (Stored::never) are neither.
StudyDifferences study_differences(const Study& stored, const Study& current);

// The study with its participant-facing texts emptied: two studies of the same design have the same
// to_toml(design_of(s), false).
Study design_of(const Study& study);

}  // namespace tava::study

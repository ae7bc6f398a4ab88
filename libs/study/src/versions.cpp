#include "tava/study/versions.hpp"

#include <set>

#include "questionnaire_toml.hpp"
#include "task_toml.hpp"
#include "tava/study/params.hpp"

namespace tava::study {

namespace {

void empty_texts(Questionnaire& q) {
  q.title.clear(), q.intro.clear(), q.source.clear();
  q.placeholder = false;
  for (auto& item : q.items) {
    item.text.clear();
    item.anchors.clear();
  }
}

}  // namespace

Study design_of(const Study& study) {
  Study s = study;
  for (const Param& p : study_params()) {
    if (const auto* t = std::get_if<TextParam>(&p.value); t != nullptr && t->shown) t->ref(s).clear();
  }
  s.testbed.comprehension.clear();
  for (auto& q : s.questionnaires) empty_texts(q);
  return s;
}

StudyDifferences study_differences(const Study& stored, const Study& current) {
  StudyDifferences out;
  for (const Param& p : study_params()) {
    if (p.stored == Stored::never || param_text(p, stored) == param_text(p, current)) continue;
    const auto* t = std::get_if<TextParam>(&p.value);
    (t != nullptr && t->shown ? out.texts : out.design).push_back(p.path());
  }
  // The comprehension questions are a structured key of the table: their wording and answers are instructions.
  for (auto& key : out.design) {
    if (key == "testbed.comprehension") {
      out.texts.push_back(key);
      key.clear();
    }
  }
  std::erase(out.design, std::string());
  const auto task_text = [](const Study& s) { return s.task_tables ? task_toml(*s.task_tables) : std::string(); };
  if (task_text(stored) != task_text(current)) out.design.emplace_back("objectives and actions");
  std::set<std::string> ids;
  for (const auto& q : stored.questionnaires) ids.insert(q.id);
  for (const auto& q : current.questionnaires) ids.insert(q.id);
  for (const auto& id : ids) {
    const Questionnaire* a = stored.questionnaire(id);
    const Questionnaire* b = current.questionnaire(id);
    if (a == nullptr || b == nullptr) {
      out.design.push_back("questionnaire." + id);
      continue;
    }
    if (questionnaire_toml(*a) == questionnaire_toml(*b)) continue;
    Questionnaire da = *a, db = *b;
    empty_texts(da), empty_texts(db);
    (questionnaire_toml(da) == questionnaire_toml(db) ? out.texts : out.design).push_back("questionnaire." + id);
  }
  // Anything else the stored definition holds (the design's whole text is the judge).
  if (out.design.empty() && to_toml(design_of(stored), false) != to_toml(design_of(current), false))
    out.design.emplace_back("the study file");
  return out;
}

}  // namespace tava::study

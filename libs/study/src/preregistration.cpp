#include "tava/study/preregistration.hpp"

#include "preregistration_toml.hpp"

namespace tava::study {

std::vector<std::string> contrast_strategies(const std::string& contrast) {
  const auto at = contrast.find(" vs ");
  if (at == std::string::npos) return {};
  return {contrast.substr(0, at), contrast.substr(at + 4)};
}

Preregistration read_preregistration(toml_io::TableReader& top) {
  Preregistration p;
  toml_io::TableReader t = top.table("preregistration");
  p.participants = static_cast<int>(t.integer("participants", 0, 0, 100000000));
  p.alpha = t.number("alpha", p.alpha, 1e-6, 0.5);
  p.stopping_rule = t.string("stopping_rule", "");
  p.exclusions = t.strings("exclusions", {});
  for (const auto& e : p.exclusions) {
    if (e != "flag_fast" && e != "flag_hidden")
      t.fail("exclusions", "'" + e + "' is not a participants.csv flag (flag_fast, flag_hidden)");
  }
  if (const toml::array* list = t.array("hypothesis")) {
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::node& node = *list->get(i);
      if (!node.is_table()) t.fail("hypothesis", "must be a list of tables ([[preregistration.hypothesis]])");
      toml_io::TableReader h(node.as_table(), "preregistration.hypothesis[" + std::to_string(i + 1) + "]",
                             top.source());
      Hypothesis x;
      std::string fallback = std::to_string(i + 1);
      fallback.insert(0, 1, 'H');
      x.id = h.string("id", fallback);
      x.measure = h.string("measure", "");
      if (x.measure.empty()) h.fail("measure", "required (a missions.csv column, e.g. average_trust)");
      x.contrast = h.string("contrast", "omnibus");
      const bool pair = contrast_strategies(x.contrast).size() == 2;
      if (x.contrast != "omnibus" && !pair)
        h.fail("contrast", "'" + x.contrast + "' is not \"omnibus\" or \"<strategy> vs <strategy>\"");
      x.direction = h.string("direction", "two-sided");
      if (x.direction != "two-sided" && !(pair && (x.direction == "greater" || x.direction == "less")))
        h.fail("direction",
               "'" + x.direction + "' is not " +
                   (pair ? "two-sided, greater or less" : "two-sided (the omnibus test has no direction)"));
      h.finish();
      p.hypotheses.push_back(std::move(x));
    }
  }
  t.finish();
  return p;
}

std::string preregistration_toml(const Preregistration& p) {
  if (p.empty()) return "";
  using toml_io::quoted;
  std::string o = "\n[preregistration]\n";
  o += "participants = " + std::to_string(p.participants) + "\n";
  o += "alpha = " + toml_io::number(p.alpha) + "\n";
  o += "stopping_rule = " + quoted(p.stopping_rule) + "\n";
  o += "exclusions = [";
  for (std::size_t i = 0; i < p.exclusions.size(); ++i) {
    if (i > 0) o += ", ";
    o += quoted(p.exclusions[i]);
  }
  o += "]\n";
  for (const auto& h : p.hypotheses) {
    o += "\n[[preregistration.hypothesis]]\nid = " + quoted(h.id) + "\nmeasure = " + quoted(h.measure) +
         "\ncontrast = " + quoted(h.contrast) + "\ndirection = " + quoted(h.direction) + "\n";
  }
  return o;
}

}  // namespace tava::study

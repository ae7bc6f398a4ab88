#include "tava/report/preregistration.hpp"

#include <cmath>

#include "tava/core/error.hpp"
#include "tava/study/preregistration.hpp"
#include "tava/study/study.hpp"

namespace tava::report {

namespace {

const nlohmann::json& need(const nlohmann::json& doc, const char* key) {
  if (!doc.is_object() || !doc.contains(key))
    throw InvalidInput(std::string("--plan: no \"") + key + "\" (not a plan of tava preregister)");
  return doc.at(key);
}

std::optional<double> number_of(const nlohmann::json& v) {
  if (v.is_number()) return v.get<double>();
  return std::nullopt;
}

std::string p_text(double p) {
  char buf[32];
  if (p < 0.001) return "p < .001";
  std::snprintf(buf, sizeof buf, "p = %.3f", p);
  return buf;
}

}  // namespace

PlanCheck check_plan(const nlohmann::json& plan, const Report& report, const PlanData& data) {
  PlanCheck out;
  const double alpha = need(need(plan, "analysis"), "alpha").get<double>();
  const std::string study = need(plan, "study").get<std::string>();
  const std::string sha = need(plan, "study_sha256").get<std::string>();
  const int planned = need(plan, "planned_participants").get<int>();

  if (!data.study_sha256)
    out.deviations.push_back("no study.toml beside the data: the study definition cannot be checked against the plan");
  else if (*data.study_sha256 != sha)
    out.deviations.push_back("another study definition: the data's SHA-256 is " + *data.study_sha256 + ", the plan's " +
                             sha);
  std::size_t n = 0;
  bool found = false;
  for (const auto& s : report.studies) {
    if (s.name == study || report.studies.size() == 1) n = s.participants, found = true;
  }
  if (!found) out.deviations.push_back("no study '" + study + "' in missions.csv");
  if (found && static_cast<int>(n) != planned)
    out.deviations.push_back("another N: " + std::to_string(n) + " participants analysed, " + std::to_string(planned) +
                             " planned");
  for (const auto& p : data.excluded_beyond_rules)
    out.deviations.push_back("participant " + p + " excluded without a flag of the plan's exclusion rules");
  for (const auto& p : data.flagged_not_excluded)
    out.deviations.push_back("participant " + p + " has a flag of the plan's exclusion rules but is not excluded");
  if (!data.participants_file && !need(need(plan, "analysis"), "exclusions").empty())
    out.deviations.push_back("no participants.csv: the exclusion rules cannot be checked");

  std::string md = "## Preregistration\n\nPlan of study " + study + " (" + sha.substr(0, 12) + "…), α = ";
  char a[32];
  std::snprintf(a, sizeof a, "%g", alpha);
  md += std::string(a) + ", planned N = " + std::to_string(planned) + ".\n\n";
  md += "| hypothesis | measure | contrast | direction | result | verdict |\n|---|---|---|---|---|---|\n";
  out.json = {{"hypotheses", nlohmann::json::array()}};
  for (const auto& h : need(plan, "hypotheses")) {
    const std::string id = need(h, "id"), measure = need(h, "measure"), contrast = need(h, "contrast"),
                      direction = need(h, "direction");
    std::string result = "no result for this measure", verdict = "not tested";
    for (const auto& r : report.results) {
      if (r.value("measure", "") != measure ||
          (r.contains("study") && r["study"] != study && report.studies.size() > 1))
        continue;
      if (r["reported"].is_null()) {
        result = r.value("note", "untested");
        break;
      }
      const bool gg = r["reported"]["correction"] == "greenhouse-geisser";
      if (contrast == "omnibus") {
        const auto p = number_of(gg ? r["greenhouse_geisser"]["p"] : r["anova"]["p"]);
        if (p) {
          result = r["reported"]["text"].get<std::string>();
          verdict = *p < alpha ? "supported" : "not supported";
        }
        break;
      }
      const auto pair = study::contrast_strategies(contrast);
      if (pair.size() != 2)
        throw InvalidInput("plan.json: hypothesis " + id + ": contrast '" + contrast +
                           "' is neither 'omnibus' nor '<strategy> vs <strategy>'");
      const std::string& first = pair[0];
      const std::string& second = pair[1];
      for (const auto& c : r["pairwise"]) {
        const bool same = c["a"] == first && c["b"] == second, flipped = c["a"] == second && c["b"] == first;
        if (!same && !flipped) continue;
        const auto p = number_of(c["p_bonferroni"]);
        const double d = c["mean_difference"].get<double>() * (flipped ? -1.0 : 1.0);
        char buf[96];
        std::snprintf(buf, sizeof buf, "mean difference %.3g, Bonferroni ", d);
        result = std::string(buf) + (p ? p_text(*p) : "p undefined");
        if (!p) break;
        const bool significant = *p < alpha;
        const bool right_way = direction == "two-sided" || (direction == "greater" ? d > 0 : d < 0);
        verdict = significant && right_way ? "supported" : "not supported";
        if (significant && !right_way) verdict += " (significant in the other direction)";
      }
      break;
    }
    md += "| " + id + " | `" + measure + "` | " + contrast + " | " + direction + " | " + result + " | " + verdict +
          " |\n";
    out.json["hypotheses"].push_back({{"id", id},
                                      {"measure", measure},
                                      {"contrast", contrast},
                                      {"direction", direction},
                                      {"result", result},
                                      {"verdict", verdict}});
  }
  md += out.deviations.empty() ? "\nNo deviations from the plan.\n" : "\n**Deviations from the plan:**\n\n";
  for (const auto& d : out.deviations) md += "- " + d + "\n";
  out.json["deviations"] = out.deviations;
  out.markdown = md;
  return out;
}

PlanData plan_data(const nlohmann::json& plan, const std::optional<std::string>& study_sha256,
                   const std::optional<stats::CsvTable>& participants) {
  PlanData data;
  data.study_sha256 = study_sha256;
  if (!participants) return data;
  data.participants_file = true;
  std::vector<std::string> rules;
  if (plan.contains("analysis") && plan["analysis"].contains("exclusions"))
    rules = plan["analysis"]["exclusions"].get<std::vector<std::string>>();
  const auto& t = *participants;
  const auto id = t.column("participant"), excluded = t.column("excluded");
  for (std::size_t r = 0; r < t.num_rows(); ++r) {
    bool flagged = false;
    for (const auto& rule : rules) {
      const auto c = t.find_column(rule);
      if (c && t.at(r, *c) == "1") flagged = true;
    }
    const bool out = t.at(r, excluded) == "1";
    if (out && !flagged) data.excluded_beyond_rules.push_back(t.at(r, id));
    if (flagged && !out) data.flagged_not_excluded.push_back(t.at(r, id));
  }
  return data;
}

nlohmann::json study_plan(const study::Study& study, const std::string& study_sha256) {
  const auto& pre = study.preregistration;
  if (pre.hypotheses.empty()) return nullptr;
  nlohmann::json hypotheses = nlohmann::json::array();
  for (const auto& h : pre.hypotheses)
    hypotheses.push_back({{"id", h.id}, {"measure", h.measure}, {"contrast", h.contrast}, {"direction", h.direction}});
  return {{"study", study.name},
          {"study_sha256", study_sha256},
          {"hypotheses", hypotheses},
          {"analysis", {{"alpha", pre.alpha}, {"exclusions", pre.exclusions}}},
          {"planned_participants", pre.participants}};
}

void add_plan_check(Report& report, const PlanCheck& check) {
  for (auto& f : report.files) {
    if (f.path == "report.md") f.content += "\n" + check.markdown;
    if (f.path == "report.html") {
      std::string html = "<section id=\"preregistration\"><pre>";
      for (char c : check.markdown)
        html += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
      html += "</pre></section>\n";
      f.content.insert(f.content.rfind("</body>"), html);
    }
  }
  report.files.push_back({"preregistration.md", check.markdown});
  report.files.push_back({"preregistration.json", check.json.dump(2) + "\n"});
  report.preregistration = check.json;
}

}  // namespace tava::report

// `tava preregister --study FILE --out DIR`: the analysis plan of a study file's [preregistration] table as
// plan.json and plan.md (docs/stats.md, "Preregistration"): the study definition's SHA-256 (of its stored form,
// to_toml(study, false), which `tava export`'s study.toml holds), each hypothesis with its test, α, the
// sphericity rule, the post-hoc correction, the exclusion rules, the planned N with its simulated power
// (`tava power`'s machinery) and the stopping rule. `tava report --plan plan.json` checks the data against it.
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "progress.hpp"
#include "tava/core/error.hpp"
#include "tava/core/version.hpp"
#include "tava/server/protect.hpp"
#include "tava/sim/power.hpp"
#include "tava/study/files.hpp"
#include "tava/study/measures.hpp"
#include "tava/study/study.hpp"

namespace fs = std::filesystem;

namespace tava::cli {

namespace {

std::string percent(double p) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.0f %%", 100.0 * p);
  return buf;
}

}  // namespace

void add_preregister_command(CLI::App& app) {
  struct Options {
    std::string study, out, replications = "100", seed = "1", threads;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "preregister", "write the analysis plan of a study file's [preregistration] table: plan.json and plan.md");
  cmd->add_option("--study", opt->study, "the study file (.toml) with a [preregistration] table")->required();
  cmd->add_option("--out", opt->out, "the folder for plan.json and plan.md (created if missing)")->required();
  cmd->add_option("--replications", opt->replications, "simulated studies for the planned N's power")
      ->capture_default_str();
  cmd->add_option("--seed", opt->seed, "root seed of the power simulation")->capture_default_str();
  cmd->add_option("--threads", opt->threads, "worker threads (default: all cores); does not change the output");
  cmd->add_flag("--json", opt->json, "print plan.json");
  cmd->callback([opt] {
    const study::Study st = study::load_study(opt->study);
    const auto& pre = st.preregistration;
    if (pre.hypotheses.empty())
      throw InvalidInput("--study: " + opt->study + " has no [[preregistration.hypothesis]] table");
    if (pre.participants < 2)
      throw InvalidInput("--study: " + opt->study + ": [preregistration] participants = " +
                         std::to_string(pre.participants) + " is not a planned N (at least 2)");
    std::vector<std::string> strategies;
    for (auto s : st.strategies) strategies.emplace_back(to_string(s));
    std::vector<std::string> measures;
    for (const auto& m : study::table1_measures()) measures.emplace_back(m.column);
    for (const auto& q : st.questionnaires)
      for (const auto& s : q.scores) measures.push_back(q.column(s));
    const auto pairs = sim::strategy_pairs(st);
    for (const auto& h : pre.hypotheses) {
      if (std::find(measures.begin(), measures.end(), h.measure) == measures.end())
        throw InvalidInput("--study: hypothesis " + h.id + ": measure '" + h.measure +
                           "' is not a measure of the report (a Table 1 measure or a questionnaire score)");
      for (const auto& s : study::contrast_strategies(h.contrast)) {
        if (std::find(strategies.begin(), strategies.end(), s) == strategies.end())
          throw InvalidInput("--study: hypothesis " + h.id + ": contrast '" + h.contrast + "': '" + s +
                             "' is not a strategy of the study");
      }
    }
    sim::PowerOptions o;
    o.participants = {pre.participants};
    o.replications = static_cast<int>(parse_integer("--replications", opt->replications, 1, 100000));
    o.seed = static_cast<std::uint64_t>(parse_integer("--seed", opt->seed, 0, 9007199254740991L));
    o.alpha = pre.alpha;
    o.threads = parse_threads(opt->threads);
    Progress progress("simulated studies");
    o.progress = [&](long done, long total) { progress.update(done, total); };
    const sim::StudyRunner runner(st);
    const auto cells = sim::summarize_power(sim::run_power(runner, o), pre.alpha);

    const std::string definition = study::to_toml(st, false);
    nlohmann::json hypotheses = nlohmann::json::array();
    std::string md_h;
    for (const auto& h : pre.hypotheses) {
      const auto pair = study::contrast_strategies(h.contrast);
      nlohmann::json power = nullptr;
      for (const auto& c : cells) {
        if (c.measure != h.measure) continue;
        if (pair.empty()) power = c.power;
        for (std::size_t k = 0; k < pairs.size() && !pair.empty(); ++k) {
          if (pairs[k] == pair[0] + " vs " + pair[1] || pairs[k] == pair[1] + " vs " + pair[0])
            power = c.pairwise_power[k];
        }
      }
      const std::string test = pair.empty() ? "one-way repeated-measures ANOVA over the strategies (F test)"
                                            : "paired t-test " + h.contrast + ", Bonferroni over the " +
                                                  std::to_string(pairs.size()) + " strategy pairs" +
                                                  (h.direction == "two-sided" ? "" : ", the sign of the difference");
      hypotheses.push_back({{"id", h.id},
                            {"measure", h.measure},
                            {"contrast", h.contrast},
                            {"direction", h.direction},
                            {"test", test},
                            {"power", power}});
      md_h += "| " + h.id + " | `" + h.measure + "` | " + h.contrast + " | " + h.direction + " | " + test + " | " +
              (power.is_null() ? "not simulable (a questionnaire measure)" : percent(power.get<double>())) + " |\n";
    }
    const nlohmann::json plan = {
        {"tool", std::string(kToolName)},
        {"study", st.name},
        {"study_sha256", server::sha256_hex(definition)},
        {"hypotheses", hypotheses},
        {"analysis",
         {{"test", "one-way repeated-measures ANOVA over the strategies, participants with every mission"},
          {"alpha", pre.alpha},
          {"sphericity", "Mauchly's test at .05; when it rejects, Greenhouse-Geisser corrected df and p"},
          {"post_hoc", "paired t-tests between the strategies, Bonferroni-adjusted"},
          {"exclusions", pre.exclusions}}},
        {"planned_participants", pre.participants},
        {"power", {{"replications", o.replications}, {"seed", o.seed}, {"alpha", pre.alpha}}},
        {"stopping_rule", pre.stopping_rule}};
    std::string md = "# Preregistration: " + st.name + "\n\nStudy definition SHA-256: `" +
                     plan["study_sha256"].get<std::string>() + "` (" + std::string(kToolName) + ").\n\n";
    md += "## Hypotheses\n\n| id | measure | contrast | direction | test | power at N = " +
          std::to_string(pre.participants) + " |\n|---|---|---|---|---|---|\n" + md_h;
    md += "\nPower: the share of " + std::to_string(o.replications) + " simulated studies of " +
          std::to_string(pre.participants) + " participants (seed " + std::to_string(o.seed) +
          ", tava power) whose test rejected at α (pairs: two-sided, Bonferroni-adjusted).\n\n";
    md += "## Analysis\n\n- α = " + format_value(pre.alpha) +
          "\n- One-way repeated-measures ANOVA over the strategies (participants with every mission).\n"
          "- Sphericity: Mauchly's test at .05; when it rejects, Greenhouse–Geisser corrected df and p.\n"
          "- Post hoc: paired t-tests between the strategies, Bonferroni-adjusted.\n- Exclusions: ";
    if (pre.exclusions.empty()) md += "none";
    for (std::size_t i = 0; i < pre.exclusions.size(); ++i) {
      if (i > 0) md += ", ";
      md += "participants with `" + pre.exclusions[i] + "` = 1 (participants.csv)";
    }
    md += "; no other participant is excluded.\n\n## Sample\n\n- Planned N: " + std::to_string(pre.participants) +
          " participants.\n- Stopping rule: " + (pre.stopping_rule.empty() ? "(none given)" : pre.stopping_rule) + "\n";
    const fs::path dir(opt->out);
    study::create_folder(dir);
    study::write_file_atomic(dir / "plan.json", plan.dump(2) + "\n");
    study::write_file_atomic(dir / "plan.md", md);
    emit(opt->json, plan, [&] {
      std::cout << "plan written to " << (dir / "plan.md").string() << " and " << (dir / "plan.json").string() << "\n";
    });
  });
}

}  // namespace tava::cli

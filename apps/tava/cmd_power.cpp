// `tava power`: how many participants does a study need? Repeats the simulated study and reports, per
// measure, the fraction of replications in which the repeated-measures ANOVA is significant.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "progress.hpp"
#include "tava/core/error.hpp"
#include "tava/core/version.hpp"
#include "tava/sim/power.hpp"
#include "tava/study/codebook.hpp"
#include "tava/study/files.hpp"

namespace fs = std::filesystem;

namespace tava::cli {

// Prints the power table and writes power.csv into `out` (when not empty); also `tava merge` of power shards.
void report_power(const study::Study& st, const std::vector<sim::ReplicationResult>& results, double alpha,
                  const std::string& out, bool json) {
  const auto cells = sim::summarize_power(results, alpha);
  const auto pairs = sim::strategy_pairs(st);
  nlohmann::json doc = nlohmann::json::array();
  for (const auto& c : cells) {
    nlohmann::json pairwise = nlohmann::json::array();
    for (std::size_t k = 0; k < pairs.size(); ++k)
      pairwise.push_back({{"pair", pairs[k]}, {"power", c.pairwise_power[k]}});
    doc.push_back({{"participants", c.participants},
                   {"measure", c.measure},
                   {"replications", c.replications},
                   {"power", c.power},
                   {"pairwise", pairwise}});
  }
  if (!out.empty()) {  // beside replications.csv
    study::write_file_atomic(fs::path(out) / "power.csv", sim::power_csv(st, cells));
    study::write_datapackage(out, st.name + "-power",
                             {study::power_codebook(pairs), study::replications_codebook(pairs.size())});
  }
  emit(json, {{"study", st.name}, {"alpha", alpha}, {"power", doc}}, [&] {
    std::vector<int> sizes;
    for (const auto& c : cells)
      if (std::find(sizes.begin(), sizes.end(), c.participants) == sizes.end()) sizes.push_back(c.participants);
    std::cout << "power of the repeated-measures ANOVA over " << st.strategies.size() << " strategies (" << st.name
              << ", alpha " << alpha << ", Greenhouse-Geisser when Mauchly rejects; " << cells.front().replications
              << " replications per size)\n\n";
    char line[512];
    std::snprintf(line, sizeof line, "%-48s", "measure / participants");
    std::cout << line;
    for (int n : sizes) std::printf("%8d", n), std::fflush(stdout);
    std::cout << '\n';
    for (const auto& measure : sim::power_measures()) {
      std::snprintf(line, sizeof line, "%-48s", measure.c_str());
      std::cout << line;
      for (const auto& c : cells)
        if (c.measure == measure) std::cout << (std::snprintf(line, sizeof line, "%8.2f", c.power), line);
      std::cout << '\n';
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        std::snprintf(line, sizeof line, "  %-46s", pairs[k].c_str());
        std::cout << line;
        for (const auto& c : cells)
          if (c.measure == measure) std::cout << (std::snprintf(line, sizeof line, "%8.2f", c.pairwise_power[k]), line);
        std::cout << '\n';
      }
    }
  });
}

void add_power_command(CLI::App& app) {
  struct Options {
    std::string study = "exp2", participants = "12,24,36,48", replications = "100", seed = "1", alpha = "0.05", threads,
                out, shard;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("power", "power analysis by simulation: how many participants does the study need?");
  cmd->add_option("--study", opt->study, "exp1, exp2 or a study file (.toml)")->capture_default_str();
  cmd->add_option("--participants", opt->participants, "participant counts to try, comma-separated")
      ->capture_default_str();
  cmd->add_option("--replications", opt->replications, "simulated studies per participant count")
      ->capture_default_str();
  cmd->add_option("--seed", opt->seed, "root seed")->capture_default_str();
  cmd->add_option("--alpha", opt->alpha, "significance level")->capture_default_str();
  cmd->add_option("--threads", opt->threads, "worker threads (default: all cores); does not change the output");
  cmd->add_option("--out", opt->out, "folder for power.csv and replications.csv");
  cmd->add_option("--shard", opt->shard,
                  "I/N: run only the I-th of N slices of the replications; combine with 'tava merge'");
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt] {
    sim::PowerOptions o;
    o.participants.clear();
    for (const auto& text : split(opt->participants, ',')) {
      o.participants.push_back(static_cast<int>(parse_integer("--participants", text, 2, 100000)));
    }
    o.replications = static_cast<int>(parse_integer("--replications", opt->replications, 1, 1000000));
    o.seed = static_cast<std::uint64_t>(parse_integer("--seed", opt->seed, 0, 9007199254740991L));
    o.alpha = parse_number("--alpha", opt->alpha, 1e-12, 0.5);
    o.threads = parse_threads(opt->threads);
    const study::Study st = study::load_study(opt->study);
    const sim::StudyRunner runner(st);
    const Shard shard = opt->shard.empty() ? Shard{} : parse_shard(opt->shard);
    if (!opt->shard.empty() && opt->out.empty()) {
      throw InvalidInput("--shard: needs --out (the shard's folder, for 'tava merge')");
    }
    const int shard_index = shard.index, shard_count = shard.count;
    o.first_replication = shard.first(o.replications);
    o.last_replication = shard.last(o.replications);
    Progress progress("simulated studies");
    o.progress = [&](long done, long total) { progress.update(done, total); };
    const auto results = sim::run_power(runner, o);
    if (!opt->out.empty()) {
      const fs::path dir(opt->out);
      study::create_folder(dir);
      study::write_file_atomic(dir / "replications.csv", sim::replications_csv(st, results));
      study::write_file_atomic(dir / "study.toml", study::to_toml(st));
      study::write_file_atomic(dir / "run.json", nlohmann::json{{"tool", std::string(kToolName)},
                                                                {"kind", "power"},
                                                                {"study", st.name},
                                                                {"seed", o.seed},
                                                                {"participants", o.participants},
                                                                {"replications", o.replications},
                                                                {"alpha", o.alpha}}
                                                         .dump(2) +
                                                     "\n");
      if (!opt->shard.empty()) {
        study::write_file_atomic(
            dir / "shard.json",
            nlohmann::json{{"kind", "power"}, {"shard", shard_index}, {"shards", shard_count}}.dump(2) + "\n");
      }
    }
    if (results.empty()) {
      std::cout << "shard " << shard_index << "/" << shard_count << " holds no replications\n";
      return;
    }
    report_power(st, results, o.alpha, opt->shard.empty() ? opt->out : std::string(), opt->json);
  });
}

}  // namespace tava::cli

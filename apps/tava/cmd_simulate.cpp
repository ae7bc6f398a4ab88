// `tava simulate` and `tava merge`: in-silico studies, optionally in deterministic shards.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "progress.hpp"
#include "study_checks.hpp"
#include "tava/core/error.hpp"
#include "tava/core/version.hpp"
#include "tava/sim/study_runner.hpp"
#include "tava/sim/summary.hpp"
#include "tava/study/codebook.hpp"
#include "tava/study/files.hpp"
#include "tava/study/measures.hpp"
#include "tava/study/prior_file.hpp"

namespace fs = std::filesystem;

namespace tava::cli {

namespace {

// The summary table of the simulated measures: mean ± SD per strategy.
void print_summary(const sim::MeasureSummary& summary, std::ostream& out) {
  const auto& measures = study::simulated_measures();
  const auto title = [](std::string column) {
    std::replace(column.begin(), column.end(), '_', ' ');
    return column;
  };
  char cell[256];
  std::snprintf(cell, sizeof cell, "%-22s ", "strategy");
  out << cell;
  for (const auto& m : measures) out << (std::snprintf(cell, sizeof cell, "%-16s ", title(m).c_str()), cell);
  out << "n\n";
  for (const auto& name : summary.strategies()) {
    const auto cells = summary.cells(name);
    out << (std::snprintf(cell, sizeof cell, "%-22s ", name.c_str()), cell);
    for (const auto& c : cells) {
      char value[64];
      std::snprintf(value, sizeof value, "%.2f ± %.2f", c.mean, c.sd);
      out << (std::snprintf(cell, sizeof cell, "%-17s ", value), cell);
    }
    out << cells.front().n << "\n";
  }
}

nlohmann::json summary_json(const sim::MeasureSummary& summary) {
  const auto& measures = study::simulated_measures();
  nlohmann::json doc = nlohmann::json::array();
  for (const auto& name : summary.strategies()) {
    const auto cells = summary.cells(name);
    nlohmann::json entry = {{"strategy", name}, {"n", cells.front().n}};
    for (std::size_t k = 0; k < measures.size(); ++k)
      entry[measures[k]] = {{"mean", cells[k].mean}, {"sd", cells[k].sd}};
    doc.push_back(entry);
  }
  return doc;
}

// The run description; identical for an unsharded run and for merged shards (no times, no thread count).
nlohmann::json run_json(const study::Study& st, std::uint64_t seed, int participants) {
  return {{"tool", std::string(kToolName)},
          {"study", st.name},
          {"seed", seed},
          {"participants", participants},
          {"missions_per_participant", st.missions()},
          {"sites", st.sites},
          {"files", {"missions.csv", "trials.csv", "study.toml"}}};
}

// datapackage.json of a simulated study's folder (missions.csv, trials.csv under the study's objectives).
void write_study_package(const fs::path& dir, const study::Study& st) {
  const study::Schema schema(st.scenario());
  study::write_datapackage(dir.string(), st.name, {study::missions_codebook(schema), study::trials_codebook(schema)},
                           {{"title", "tava simulate: study " + st.name}});
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  struct Options {
    std::string study = "exp2", participants = "24", seed = "1", out, threads, shard, print_study;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "simulate", "run an in-silico study with simulated participants; writes missions.csv and trials.csv (data.md)");
  cmd->add_option("--study", opt->study, "exp1, exp2, or a study file (.toml)")->capture_default_str();
  cmd->add_option("--participants", opt->participants, "number of simulated participants")->capture_default_str();
  cmd->add_option("--seed", opt->seed, "root seed: the same seed gives byte-identical files")->capture_default_str();
  cmd->add_option("--out", opt->out, "output folder (created if missing)");
  cmd->add_option("--threads", opt->threads, "worker threads (default: all cores); does not change the output");
  cmd->add_option(
      "--shard", opt->shard,
      "I/N: run only the I-th of N deterministic slices of the participants (1-based); combine with 'tava merge'");
  cmd->add_option("--print-study", opt->print_study,
                  "print the preset (exp1, exp2) or study file as a study file, and exit");
  cmd->add_flag("--json", opt->json, "print the summary as JSON");
  cmd->callback([opt] {
    if (!opt->print_study.empty()) {
      const study::Study printed = study::load_study(opt->print_study);
      std::cout << study::to_toml(printed);
      print_study_checks(std::cerr, printed);  // stderr: stdout stays a study file
      return;
    }
    if (opt->out.empty()) throw InvalidInput("--out: required (the folder for missions.csv and trials.csv)");
    const study::Study st = study::load_study(opt->study);
    const int participants = static_cast<int>(parse_integer("--participants", opt->participants, 1, 100000000));
    const auto seed = static_cast<std::uint64_t>(parse_integer("--seed", opt->seed, 0, 9007199254740991L));
    const int threads = parse_threads(opt->threads);
    const Shard shard = opt->shard.empty() ? Shard{} : parse_shard(opt->shard);

    const sim::StudyRunner runner(st);
    const fs::path dir(opt->out);
    study::create_folder(dir);

    study::AtomicFile missions(dir / "missions.csv"), trials(dir / "trials.csv");
    const study::Schema schema(st.scenario());
    missions.write(study::missions_header(schema));
    trials.write(study::trials_header(schema));
    sim::MeasureSummary summary;
    sim::RunOptions run;
    run.seed = seed;
    run.first = shard.first(participants);
    run.last = shard.last(participants);
    run.threads = threads;
    Progress progress("participants");
    run.progress = [&](long done, long total) { progress.update(done, total); };
    runner.run(run, [&](sim::ParticipantResult&& r) {
      missions.write(r.missions_csv);
      trials.write(r.trials_csv);
      for (const auto& row : r.missions) summary.add(row);
    });
    missions.commit();
    trials.commit();
    study::write_file_atomic(dir / "study.toml", study::to_toml(st));
    study::write_file_atomic(dir / "run.json", run_json(st, seed, participants).dump(2) + "\n");
    write_study_package(dir, st);
    if (!opt->shard.empty()) {
      study::write_file_atomic(dir / "shard.json", nlohmann::json{{"shard", shard.index},
                                                                  {"shards", shard.count},
                                                                  {"first_participant", run.first + 1},
                                                                  {"last_participant", run.last}}
                                                           .dump(2) +
                                                       "\n");
    }

    const auto& population = runner.sampler().trust_population();
    nlohmann::json doc = {{"study", st.name},
                          {"participants", run.last - run.first},
                          {"seed", seed},
                          {"prior", st.prior},
                          {"out", dir.string()},
                          {"trust_population",
                           {{"source", population.source},
                            {"members", population.members.size()},
                            {"clamped", population.clamped},
                            {"rejected", population.rejected}}},
                          {"summary", summary_json(summary)}};
    emit(opt->json, doc, [&] {
      std::cout << "study " << st.name << ": " << run.last - run.first << " simulated participants";
      if (!opt->shard.empty()) std::cout << " (shard " << shard.index << "/" << shard.count << ")";
      std::cout << " x " << st.missions() << " missions x " << st.sites << " sites, seed " << seed << ", robot prior "
                << st.prior << "\n"
                << "trust parameters: " << population.members.size() << " members of " << population.source << " ("
                << population.clamped << " clamped into the estimator bounds, " << population.rejected
                << " rejected)\n\n";
      print_summary(summary, std::cout);
      std::cout << "\nwrote " << (dir / "missions.csv").string() << " and " << (dir / "trials.csv").string() << '\n';
    });
  });
}

void add_merge_command(CLI::App& app) {
  struct Options {
    std::vector<std::string> shards;
    std::string out;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("merge", "combine the shards of 'tava simulate --shard' into the files of one unsharded run");
  cmd->add_option("shards", opt->shards, "the shard folders")->required();
  cmd->add_option("--out", opt->out, "output folder")->required();
  cmd->callback([opt] {
    struct ShardDir {
      fs::path dir;
      Shard shard;
    };
    std::vector<ShardDir> dirs;
    std::string study_toml, run_text, kind;
    for (const auto& d : opt->shards) {
      const fs::path dir(d);
      nlohmann::json meta;
      try {
        meta = nlohmann::json::parse(study::read_text_file((dir / "shard.json").string()));
      } catch (const nlohmann::json::exception& e) {
        throw InvalidInput((dir / "shard.json").string() + ": not a shard description (" + e.what() + ")");
      }
      const auto integer = [&](const char* key) {
        if (!meta.contains(key) || !meta[key].is_number_integer()) {
          throw InvalidInput((dir / "shard.json").string() + ": \"" + key + "\" must be an integer");
        }
        return meta[key].get<int>();
      };
      dirs.push_back({dir, {integer("shard"), integer("shards")}});
      const std::string this_kind =
          meta.contains("kind") && meta["kind"].is_string() ? meta["kind"].get<std::string>() : "study";
      if (!kind.empty() && this_kind != kind)
        throw InvalidInput(d + ": a " + this_kind + " shard among " + kind + " shards");
      kind = this_kind;
      const std::string toml = study::read_text_file((dir / "study.toml").string());
      const std::string run = study::read_text_file((dir / "run.json").string());
      if (study_toml.empty()) {
        study_toml = toml;
        run_text = run;
      } else if (toml != study_toml || run != run_text) {
        throw InvalidInput(d + ": belongs to another study, seed or participant count than " + opt->shards[0]);
      }
    }
    std::sort(dirs.begin(), dirs.end(),
              [](const ShardDir& a, const ShardDir& b) { return a.shard.index < b.shard.index; });
    const int count = dirs[0].shard.count;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      if (dirs[i].shard.count != count || dirs[i].shard.index != static_cast<int>(i) + 1) {
        throw InvalidInput("merge: needs shards 1.." + std::to_string(count) + " exactly once each; " +
                           (dirs[i].shard.index == static_cast<int>(i)
                                ? "shard " + std::to_string(i) + " appears twice"
                                : "shard " + std::to_string(i + 1) + " is missing"));
      }
    }
    if (static_cast<int>(dirs.size()) != count) {
      throw InvalidInput("merge: shard " + std::to_string(dirs.size() + 1) + " of " + std::to_string(count) +
                         " is missing");
    }
    const fs::path out(opt->out);
    study::create_folder(out);
    study::write_file_atomic(out / "study.toml", study_toml);
    study::write_file_atomic(out / "run.json", run_text);
    if (kind == "power") {  // replications in the order of one unsharded run: (participants, replication, measure)
      const study::Study st = study::parse_study(study_toml, (out / "study.toml").string());
      const nlohmann::json run = nlohmann::json::parse(run_text);
      const auto sizes = run.at("participants").get<std::vector<int>>();
      std::vector<std::vector<sim::ReplicationResult>> shards;
      for (const auto& d : dirs) {
        const std::string file = (d.dir / "replications.csv").string();
        shards.push_back(sim::parse_replications(study::read_text_file(file), file));
      }
      const auto results = sim::merge_replications(shards, sizes);
      study::write_file_atomic(out / "replications.csv", sim::replications_csv(st, results));
      report_power(st, results, run.at("alpha").get<double>(), out.string(), false);
      return;
    }
    long rows[2] = {0, 0};
    int file_index = 0;
    for (const char* name : {"missions.csv", "trials.csv"}) {
      study::AtomicFile merged(out / name);
      for (std::size_t i = 0; i < dirs.size(); ++i) {
        std::ifstream in(dirs[i].dir / name, std::ios::binary);
        if (!in) throw InvalidInput((dirs[i].dir / name).string() + ": cannot be read");
        std::string line;
        bool header = true;
        while (std::getline(in, line)) {
          if (header) {
            header = false;
            if (i == 0) merged.write(line + '\n');
            continue;
          }
          merged.write(line + '\n');
          ++rows[file_index];
        }
      }
      merged.commit();
      ++file_index;
    }
    write_study_package(out, study::parse_study(study_toml, (out / "study.toml").string()));
    std::cout << "merged " << count << " shards into " << out.string() << ": " << rows[0] << " missions, " << rows[1]
              << " trials\n";
  });
}

}  // namespace tava::cli

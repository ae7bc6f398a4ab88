// `tava sweep`: a full factorial grid of study-file parameters × sample sizes × replications (sim/sweep.hpp),
// resumable (one file per finished cell), in shares (`--task I/N`, `--merge`) and as a Slurm job array.
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "cli.hpp"
#include "progress.hpp"
#include "tava/core/error.hpp"
#include "tava/core/version.hpp"
#include "tava/sim/sweep.hpp"
#include "tava/study/codebook.hpp"
#include "tava/study/files.hpp"
#include "tava/study/prior_file.hpp"
#include "tava/study/study.hpp"

namespace fs = std::filesystem;

namespace tava::cli {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_sweep_interrupt(int) {
  g_stop.store(true);
}

std::string sweep_json_text(const study::Study& st, const sim::SweepSpec& spec) {
  nlohmann::json doc = sim::sweep_json(st, spec);
  doc["tool"] = std::string(kToolName);
  return doc.dump(2) + "\n";
}

// sweep.json and study.toml of `dir`: written when absent, else they must be these (a resumed or merged sweep).
void claim_folder(const fs::path& dir, const std::string& sweep_text, const std::string& study_text,
                  const std::string& option) {
  study::create_folder(dir);
  study::create_folder(dir / "cells");
  for (const auto& [name, text] : {std::pair{"sweep.json", &sweep_text}, std::pair{"study.toml", &study_text}}) {
    const fs::path file = dir / name;
    if (fs::exists(file)) {
      if (study::read_text_file(file.string()) != *text) {
        throw InvalidInput(option + ": " + dir.string() + " holds another sweep (its " + name +
                           " differs from this one's); give a new folder or the same options");
      }
    } else {
      study::write_file_atomic(file, *text);
    }
  }
}

std::vector<sim::CellResult> load_cells(const fs::path& dir, const std::vector<sim::SweepCell>& cells) {
  std::vector<sim::CellResult> out;
  for (const auto& cell : cells) {
    const fs::path file = dir / "cells" / sim::cell_file_name(cell.index);
    sim::CellResult c = sim::parse_cell(study::read_text_file(file.string()), file.string());
    if (c.cell.index != cell.index || c.cell.values != cell.values || c.cell.participants != cell.participants) {
      throw InvalidInput(file.string() + ": is not cell " + std::to_string(cell.index + 1) + " of this sweep");
    }
    out.push_back(std::move(c));
  }
  return out;
}

// sweep.csv, sweep.html and datapackage.json from the cell files of `dir` (every cell present).
void write_results(const fs::path& dir, const study::Study& st, const sim::SweepSpec& spec, bool json) {
  const auto cells = load_cells(dir, sim::sweep_cells(spec));
  study::write_file_atomic(dir / "sweep.csv", sim::sweep_csv(spec, cells));
  study::write_file_atomic(dir / "sweep.html", sim::sweep_html(st, spec, cells));
  std::vector<std::string> keys;
  for (const auto& a : spec.axes) keys.push_back(a.key);
  study::write_datapackage(dir.string(), st.name + "-sweep", {study::sweep_codebook(keys)},
                           {{"title", "tava sweep: study " + st.name}});
  emit(json, {{"study", st.name}, {"cells", cells.size()}, {"out", dir.string()}}, [&] {
    std::cout << "sweep of " << st.name << ": " << cells.size() << " cells x " << spec.replications
              << " replications; wrote " << (dir / "sweep.csv").string() << " and " << (dir / "sweep.html").string()
              << "\n";
  });
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs `argv` (no shell) and returns its standard output; IoError when it cannot run or fails.
std::string run_program(const std::vector<std::string>& argv) {
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) throw IoError("--slurm: cannot create a pipe");
  const pid_t pid = fork();
  if (pid < 0) throw IoError("--slurm: cannot start " + argv[0]);
  if (pid == 0) {
    dup2(pipe_fd[1], STDOUT_FILENO);
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(pipe_fd[1]);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = read(pipe_fd[0], buf, sizeof buf)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  close(pipe_fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw IoError("--slurm: '" + argv[0] + "' failed (exit " +
                  std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : 128) +
                  (WIFEXITED(status) && WEXITSTATUS(status) == 127 ? ": not found; is Slurm installed?)" : ")"));
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

// The parts joined (one buffer: GCC 12's -Wrestrict misfires on chains of std::string temporaries).
std::string cat(std::initializer_list<std::string_view> parts) {
  std::string s;
  for (auto p : parts) s.append(p);
  return s;
}

// sweep.sbatch (the job array: share I of N into DIR/task-I) and merge.sbatch (tava sweep --merge into DIR).
void write_slurm_scripts(const fs::path& dir, const sim::SweepSpec& spec, int tasks, int threads) {
  const std::string tava = shell_quote(fs::read_symlink("/proc/self/exe").string());
  std::string args = cat({" --study ", shell_quote((dir / "study.toml").string())});
  for (const auto& a : spec.axes) {
    std::string values = a.key;
    for (std::size_t i = 0; i < a.values.size(); ++i)
      values.append(i == 0 ? "=" : ",").append(format_value(a.values[i]));
    args.append(" --vary ").append(shell_quote(values));
  }
  args.append(" --participants ");
  for (std::size_t i = 0; i < spec.participants.size(); ++i)
    args.append(i == 0 ? "" : ",").append(std::to_string(spec.participants[i]));
  args.append(cat({" --replications ", std::to_string(spec.replications), " --seed ", std::to_string(spec.seed),
                   " --alpha ", format_value(spec.alpha), " --threads ", std::to_string(threads)}));
  const std::string logs = (dir / "slurm").string(), n = std::to_string(tasks);
  study::create_folder(logs);
  study::write_file_atomic(dir / "sweep.sbatch",
                           cat({"#!/bin/sh\n# tava sweep --slurm: share I of ", n,
                                " per array task, into task-I/ (merge.sbatch combines them)\n#SBATCH "
                                "--job-name=tava-sweep\n#SBATCH --array=1-",
                                n, "\n#SBATCH --cpus-per-task=", std::to_string(threads),
                                "\n#SBATCH --output=", shell_quote(logs + "/task-%a.out"), "\nexec ", tava, " sweep",
                                args, " --task \"$SLURM_ARRAY_TASK_ID/", n, "\" --out ", shell_quote(dir.string()),
                                "/task-\"$SLURM_ARRAY_TASK_ID\"\n"}));
  std::string shares;
  for (int i = 1; i <= tasks; ++i)
    shares.append(" ").append(shell_quote((dir / cat({"task-", std::to_string(i)})).string()));
  study::write_file_atomic(
      dir / "merge.sbatch",
      cat({"#!/bin/sh\n# tava sweep --slurm: the shares of sweep.sbatch combined into this folder\n"
           "#SBATCH --job-name=tava-sweep-merge\n#SBATCH --output=",
           shell_quote(logs + "/merge.out"), "\nexec ", tava, " sweep --merge", shares, " --out ",
           shell_quote(dir.string()), "\n"}));
}

void merge_shares(const std::vector<std::string>& dirs, const std::string& out_text, bool json) {
  std::string sweep_text, study_text;
  for (const auto& d : dirs) {
    const std::string s = study::read_text_file((fs::path(d) / "sweep.json").string());
    const std::string t = study::read_text_file((fs::path(d) / "study.toml").string());
    if (sweep_text.empty()) {
      sweep_text = s, study_text = t;
    } else if (s != sweep_text || t != study_text) {
      throw InvalidInput("--merge: " + d + " belongs to another sweep than " + dirs[0] +
                         " (sweep.json or study.toml differs)");
    }
  }
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(sweep_text);
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput("--merge: " + dirs[0] + "/sweep.json: not a sweep description (" + e.what() + ")");
  }
  const sim::SweepSpec spec = sim::parse_sweep_json(doc, dirs[0] + "/sweep.json");
  const fs::path out(out_text);
  const study::Study st = study::parse_study(study_text, dirs[0] + "/study.toml");
  claim_folder(out, sweep_text, study_text, "--out");
  const auto cells = sim::sweep_cells(spec);
  for (const auto& cell : cells) {
    const std::string name = sim::cell_file_name(cell.index);
    std::string text, from;
    for (const auto& d : dirs) {
      const fs::path file = fs::path(d) / "cells" / name;
      if (!fs::exists(file)) continue;
      const std::string t = study::read_text_file(file.string());
      if (!from.empty() && t != text) throw InvalidInput("--merge: " + file.string() + " differs from " + from);
      text = t, from = file.string();
    }
    if (from.empty()) {
      if (fs::exists(out / "cells" / name)) continue;
      throw InvalidInput("--merge: cell " + std::to_string(cell.index + 1) + " of " + std::to_string(cells.size()) +
                         " is in none of the folders (is a share unfinished?)");
    }
    if (fs::path(from) != out / "cells" / name) study::write_file_atomic(out / "cells" / name, text);
  }
  write_results(out, st, spec, json);
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  struct Options {
    std::string study = "exp2", participants = "12,24", replications = "100", seed = "1", alpha = "0.05", threads, out,
                task, max_cells, slurm;
    std::vector<std::string> vary, merge, sbatch;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "sweep", "a grid of study parameters x sample sizes x replications: means, SDs and power per cell (sweep.csv)");
  cmd->add_option("--study", opt->study, "exp1, exp2 or a study file (.toml)")->capture_default_str();
  cmd->add_option("--vary", opt->vary,
                  "KEY=V1,V2,... or KEY=LO:HI:N: a study-file key (e.g. population.kappa) and its values; repeat "
                  "for a full factorial grid");
  cmd->add_option("--participants", opt->participants, "sample sizes, comma-separated")->capture_default_str();
  cmd->add_option("--replications", opt->replications, "simulated studies per cell")->capture_default_str();
  cmd->add_option("--seed", opt->seed, "root seed; each cell's seed derives from it and the cell")
      ->capture_default_str();
  cmd->add_option("--alpha", opt->alpha, "significance level")->capture_default_str();
  cmd->add_option("--threads", opt->threads, "worker threads (default: all cores); does not change the output");
  cmd->add_option("--out", opt->out,
                  "output folder (required); a folder of the same sweep is resumed: its finished cells are kept");
  cmd->add_option("--task", opt->task, "I/N: run only the I-th of N shares of the cells; combine with --merge");
  cmd->add_option("--max-cells", opt->max_cells,
                  "finish at most this many more cells, then stop (run again to continue)");
  cmd->add_option("--merge", opt->merge, "combine the folders of --task shares into --out")->expected(1, -1);
  cmd->add_option("--slurm", opt->slurm,
                  "N: write sweep.sbatch (a job array of N shares) and merge.sbatch into --out and submit them with "
                  "sbatch, the merge after the array (--dependency=afterok)");
  cmd->add_option("--sbatch", opt->sbatch, "an option for both sbatch calls (e.g. --partition=short); repeatable")
      ->allow_extra_args(false);
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt] {
    if (opt->out.empty()) throw InvalidInput("--out: required (the sweep's folder)");
    if (!opt->merge.empty()) {
      merge_shares(opt->merge, opt->out, opt->json);
      return;
    }
    const study::Study st = study::load_study(opt->study);
    sim::SweepSpec spec;
    for (const auto& v : opt->vary) {
      spec.axes.push_back(sim::parse_axis(v, st));
      for (std::size_t k = 0; k + 1 < spec.axes.size(); ++k)
        if (spec.axes[k].key == spec.axes.back().key)
          throw InvalidInput("--vary: " + spec.axes.back().key + " is given twice");
    }
    spec.participants.clear();
    for (const auto& text : split(opt->participants, ','))
      spec.participants.push_back(static_cast<int>(parse_integer("--participants", text, 2, 100000)));
    spec.replications = static_cast<int>(parse_integer("--replications", opt->replications, 1, 1000000));
    spec.seed = static_cast<std::uint64_t>(parse_integer("--seed", opt->seed, 0, 9007199254740991L));
    spec.alpha = parse_number("--alpha", opt->alpha, 1e-12, 0.5);
    const int threads = parse_threads(opt->threads);
    double grid = static_cast<double>(spec.participants.size());
    for (const auto& a : spec.axes) grid *= static_cast<double>(a.values.size());
    if (grid > 1e6) throw InvalidInput("--vary, --participants: " + format_value(grid) + " cells; at most 1000000");
    const auto cells = sim::sweep_cells(spec);
    Shard shard;
    if (!opt->task.empty()) {
      try {
        shard = parse_shard(opt->task);
      } catch (const InvalidInput& e) {
        std::string m = e.what();
        if (m.rfind("--shard", 0) == 0) m = "--task" + m.substr(7);
        throw InvalidInput(m);
      }
    }
    const auto max_cells = opt->max_cells.empty()
                               ? std::size_t{0}
                               : static_cast<std::size_t>(parse_integer("--max-cells", opt->max_cells, 1, 1000000000));
    int tasks = 0;
    if (!opt->slurm.empty()) {
      if (!opt->task.empty()) throw InvalidInput("--slurm: cannot be combined with --task (each array task is one)");
      tasks = static_cast<int>(parse_integer("--slurm", opt->slurm, 1, 10000));
    }
    const fs::path dir = fs::absolute(opt->out);
    const std::string sweep_text = sweep_json_text(st, spec), study_text = study::to_toml(st);
    claim_folder(dir, sweep_text, study_text, "--out");

    if (!opt->slurm.empty()) {
      write_slurm_scripts(dir, spec, tasks, opt->threads.empty() ? 1 : threads);
      std::vector<std::string> submit{"sbatch", "--parsable"};
      submit.insert(submit.end(), opt->sbatch.begin(), opt->sbatch.end());
      const auto job_id = [](const std::string& parsable) { return parsable.substr(0, parsable.find(';')); };
      auto array = submit;
      array.push_back((dir / "sweep.sbatch").string());
      const std::string array_id = job_id(run_program(array));
      auto merge = submit;
      merge.push_back("--dependency=afterok:" + array_id);
      merge.push_back((dir / "merge.sbatch").string());
      const std::string merge_id = job_id(run_program(merge));
      emit(opt->json, {{"array_job", array_id}, {"merge_job", merge_id}, {"tasks", tasks}, {"out", dir.string()}}, [&] {
        std::cout << "submitted job array " << array_id << " (" << tasks << " shares) and the merge " << merge_id
                  << " after it; the results appear in " << dir.string() << "\n";
      });
      return;
    }

    std::vector<sim::SweepCell> share = cells;
    if (!opt->task.empty()) {
      const int n = static_cast<int>(cells.size());
      share.assign(cells.begin() + shard.first(n), cells.begin() + shard.last(n));
      study::write_file_atomic(dir / "task.json",
                               nlohmann::json{{"task", shard.index}, {"tasks", shard.count}}.dump(2) + "\n");
    }
    std::vector<sim::SweepCell> pending;
    for (const auto& c : share)
      if (!fs::exists(dir / "cells" / sim::cell_file_name(c.index))) pending.push_back(c);
    const std::size_t kept = share.size() - pending.size();
    if (max_cells > 0 && pending.size() > max_cells) pending.resize(max_cells);
    sim::SweepRunOptions run;
    run.threads = threads;
    Progress progress("replications");
    run.progress = [&](long done, long total) { progress.update(done, total); };
    g_stop.store(false);
    run.stop = &g_stop;
    std::size_t finished = 0;
    const auto previous = std::signal(SIGINT, on_sweep_interrupt);
    const auto previous_term = std::signal(SIGTERM, on_sweep_interrupt);
    try {
      sim::run_sweep(st, spec, pending, run, [&](sim::CellResult&& c) {
        study::write_file_atomic(dir / "cells" / sim::cell_file_name(c.cell.index), sim::cell_json(c));
        ++finished;
      });
    } catch (...) {
      std::signal(SIGINT, previous);
      std::signal(SIGTERM, previous_term);
      throw;
    }
    std::signal(SIGINT, previous);
    std::signal(SIGTERM, previous_term);
    const std::size_t done = kept + finished;
    if (done < share.size()) {
      const std::string what = std::to_string(done) + " of " + std::to_string(share.size()) +
                               " cells are done; run the same command again to continue";
      if (g_stop.load()) throw Error("sweep: interrupted; " + what, ExitCode::failure);
      emit(opt->json, {{"cells", share.size()}, {"done", done}, {"out", dir.string()}},
           [&] { std::cout << "sweep: " << what << "\n"; });
      return;
    }
    if (!opt->task.empty()) {
      emit(opt->json, {{"task", shard.index}, {"tasks", shard.count}, {"cells", share.size()}, {"out", dir.string()}},
           [&] {
             std::cout << "sweep task " << shard.index << "/" << shard.count << ": " << share.size()
                       << " cells done in " << dir.string() << "; combine the shares with 'tava sweep --merge'\n";
           });
      return;
    }
    write_results(dir, st, spec, opt->json);
  });
}

}  // namespace tava::cli

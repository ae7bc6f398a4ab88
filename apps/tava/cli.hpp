// Shared pieces of the tava command line: strict value parsing (errors name the option, the value and the
// accepted range) and output in human-readable or JSON form.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tava/core/config.hpp"
#include "tava/core/scenario.hpp"

namespace tava::cli {

// A finite number in [lo, hi]; otherwise InvalidInput "<option>: '<text>' …".
double parse_number(const std::string& option, const std::string& text, double lo, double hi);
long parse_integer(const std::string& option, const std::string& text, long lo, long hi);
std::vector<std::string> split(const std::string& text, char separator);

// `--shard I/N`: the I-th (1-based) of N deterministic slices of `total` items: [first, last).
struct Shard {
  int index = 1, count = 1;
  [[nodiscard]] int first(int total) const {
    return static_cast<int>(static_cast<long long>(index - 1) * total / count);
  }
  [[nodiscard]] int last(int total) const { return static_cast<int>(static_cast<long long>(index) * total / count); }
};
Shard parse_shard(const std::string& text);
// `--threads T` (empty: all cores).
int parse_threads(const std::string& text);

// Options every model-level command shares, with model.md's defaults.
struct ModelOptions {
  std::string kappa = "0.2", gamma = "0.9", health_cost = "10", time_cost = "10", behaviour = "brd";
  std::string study;  // a study whose task replaces the search-and-threat scenario (docs/scenarios.md)
  CLI::Option* cost_options[2] = {nullptr, nullptr};
  void add_to(CLI::App& app, bool with_gamma);
  ModelConfig config() const;   // parsed and validated
  Scenario scenario() const;    // the study's task, else the search-and-threat scenario with these costs
  nlohmann::json echo() const;  // the parameters used, for the JSON output
};

// Prints `doc` as JSON (one line, then a newline) or calls `human` for the readable form.
void emit(bool json, const nlohmann::json& doc, const std::function<void()>& human);

// A database file command (`tava backup`, `tava restore`): the required --db (SQLite file or PostgreSQL URL),
// one more required file option and --json; `run` gets the values when the command runs.
struct DbFileOptions {
  std::string db, file;
  bool json = false;
};
struct DbFileCommand {
  std::string name, description, db_help, file_option, file_help;
};
void add_db_file_command(CLI::App& app, const DbFileCommand& command,
                         std::function<void(const DbFileOptions& options)> run);

void add_solve_command(CLI::App& app);
void add_irl_command(CLI::App& app);
void add_fit_trust_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_stats_command(CLI::App& app);   // cmd_stats.cpp
void add_report_command(CLI::App& app);  // cmd_report.cpp
void add_simulate_command(CLI::App& app);
void add_merge_command(CLI::App& app);
void add_prior_command(CLI::App& app);
void add_power_command(CLI::App& app);
void add_sweep_command(CLI::App& app);        // cmd_sweep.cpp
void add_calibrate_command(CLI::App& app);    // cmd_calibrate.cpp
void add_serve_command(CLI::App& app);        // cmd_serve.cpp
void add_migrate_command(CLI::App& app);      // cmd_migrate.cpp
void add_loadtest_command(CLI::App& app);     // cmd_loadtest.cpp
void add_backup_command(CLI::App& app);       // cmd_backup.cpp
void add_codebook_command(CLI::App& app);     // cmd_codebook.cpp
void add_export_command(CLI::App& app);       // cmd_export.cpp
void add_preregister_command(CLI::App& app);  // cmd_preregister.cpp
void add_restore_command(CLI::App& app);      // cmd_restore.cpp
void add_accounts_command(CLI::App& app);     // cmd_accounts.cpp

}  // namespace tava::cli

#include "tava/sim/power.hpp"
#include "tava/study/study.hpp"

namespace tava::cli {

// Power results printed, and written as power.csv into `out` when not empty (cmd_power.cpp).
void report_power(const study::Study& study, const std::vector<sim::ReplicationResult>& results, double alpha,
                  const std::string& out, bool json);

}  // namespace tava::cli

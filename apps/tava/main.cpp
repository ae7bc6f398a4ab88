// tava: trust-aware value alignment. One command line; every error is mapped to its exit code here.
#include <iostream>
#include <string>

#include "cli.hpp"
#include "tava/core/error.hpp"
#include "tava/core/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tava: trust-aware recommendation with personalized value alignment (Bhat et al., HRI 2024)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(tava::kToolName));
  tava::cli::add_demo_command(app);
  tava::cli::add_solve_command(app);
  tava::cli::add_irl_command(app);
  tava::cli::add_fit_trust_command(app);
  tava::cli::add_stats_command(app);
  tava::cli::add_report_command(app);
  tava::cli::add_simulate_command(app);
  tava::cli::add_merge_command(app);
  tava::cli::add_prior_command(app);
  tava::cli::add_power_command(app);
  tava::cli::add_sweep_command(app);
  tava::cli::add_calibrate_command(app);
  tava::cli::add_serve_command(app);
  tava::cli::add_migrate_command(app);
  tava::cli::add_loadtest_command(app);
  tava::cli::add_backup_command(app);
  tava::cli::add_restore_command(app);
  tava::cli::add_accounts_command(app);
  tava::cli::add_codebook_command(app);
  tava::cli::add_export_command(app);
  tava::cli::add_preregister_command(app);
  // The command is the first argument that is not a flag (the top level has flags only): an unknown one is an
  // error naming it, whatever follows (CLI11 would print the top-level help for `tava UNKNOWN --help`).
  std::string names;
  for (const auto* c : app.get_subcommands({})) names += (names.empty() ? "" : ", ") + c->get_name();
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (!arg.empty() && arg[0] == '-') continue;
    const auto known = app.get_subcommands([&](const CLI::App* c) { return c->get_name() == arg; });
    if (!known.empty()) break;
    std::cerr << "tava: unknown command '" << arg << "' (commands: " << names << ")\nRun 'tava --help' for usage.\n";
    return static_cast<int>(tava::ExitCode::bad_input);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "tava: " << e.what() << "\nRun 'tava --help' or 'tava COMMAND --help' for usage.\n";
    return static_cast<int>(tava::ExitCode::bad_input);
  } catch (const tava::Error& e) {
    std::cerr << "tava: " << e.what() << '\n';
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "tava: internal error: " << e.what() << '\n';
    return static_cast<int>(tava::ExitCode::software);
  }
  return static_cast<int>(tava::ExitCode::ok);
}

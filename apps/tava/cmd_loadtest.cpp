// `tava loadtest`: N concurrent simulated participants against a running `tava serve` (libs/loadtest),
// then the check that the database holds exactly the acknowledged rows.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "tava/core/error.hpp"
#include "tava/loadtest/loadtest.hpp"
#include "tava/study/study.hpp"

namespace tava::cli {

namespace {

void print_report(const server::load::Report& r, int participants) {
  std::printf(
      "tava loadtest: %d concurrent participants, %.1f s, %ld requests (%.0f per s), %ld errors, "
      "%d participants started, %d finished the study\n",
      participants, r.wall_s, r.requests, r.wall_s > 0 ? static_cast<double>(r.requests) / r.wall_s : 0.0, r.errors,
      r.participants_started, r.participants_done);
  if (r.transport_failures > 0 || r.resume_checks > 0) {
    std::printf("  %ld requests got no answer and were re-sent; %ld resumes checked\n", r.transport_failures,
                r.resume_checks);
  }
  std::printf("  %-14s %8s %9s %9s %9s %9s\n", "request", "count", "p50 ms", "p95 ms", "p99 ms", "max ms");
  for (const auto& s : r.latency) {
    std::printf("  %-14s %8ld %9.2f %9.2f %9.2f %9.2f\n", s.kind.c_str(), s.count, s.p50_ms, s.p95_ms, s.p99_ms,
                s.max_ms);
  }
  for (const auto& e : r.error_samples) std::printf("  error: %s\n", e.c_str());
}

void print_check(const server::load::Check& c) {
  std::printf(
      "check (%s): %ld participants, %ld trial rows (%ld reported), %ld missions, %ld questionnaire items: %s\n",
      c.source.c_str(), c.participants, c.trials, c.reports, c.missions, c.items,
      c.ok() ? "OK, exactly the acknowledged rows (none lost, none twice)" : "FAILED");
  for (std::size_t i = 0; i < c.problems.size() && i < 20; ++i) std::printf("  problem: %s\n", c.problems[i].c_str());
  if (c.problems.size() > 20) std::printf("  … and %zu more\n", c.problems.size() - 20);
}

}  // namespace

void add_loadtest_command(CLI::App& app) {
  struct Options {
    std::string url, participants = "10", duration = "0", think = "0", retry = "0", seed = "1", study = "exp2",
                     admin_token, db;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "loadtest",
      "N concurrent simulated participants against a running tava serve; latencies; then checks the stored rows");
  cmd->add_option("--url", opt->url, "the server, http://HOST:PORT or https://HOST:PORT")->required();
  auto ca = std::make_shared<std::string>();
  cmd->add_option(
      "--ca-cert", *ca,
      "https: the CA certificate (PEM) to check the server's against (a self-signed one); default: the system's CAs");
  cmd->add_option("--participants", opt->participants, "concurrent participants (one connection each)")
      ->capture_default_str();
  cmd->add_option("--duration", opt->duration,
                  "seconds; 0: every participant plays the whole study once, else new participants until then")
      ->capture_default_str();
  cmd->add_option("--study", opt->study, "the study the server runs (exp1, exp2 or its .toml file)")
      ->capture_default_str();
  cmd->add_option("--think-ms", opt->think,
                  "mean pause before each request, ms (uniform in [0, 2 × mean]); 0: none, a stress test — people take "
                  "seconds per site")
      ->capture_default_str();
  cmd->add_option("--retry", opt->retry, "seconds a request is re-sent while the server does not answer (0: an error)")
      ->capture_default_str();
  cmd->add_option("--seed", opt->seed, "seed of the simulated participants")->capture_default_str();
  cmd->add_option("--admin-token", opt->admin_token,
                  "the server's admin token: the participants enrol with it as source = loadtest (left out of the "
                  "exports unless asked for), and the stored rows are checked through the admin CSV exports")
      ->required();
  cmd->add_option("--db", opt->db,
                  "check the stored rows in this database, the --db of tava serve: a SQLite file or a PostgreSQL URL "
                  "(opened read-only)");
  cmd->add_flag("--json", opt->json, "print one JSON object");
  cmd->callback([opt, ca] {
    if (!ca->empty()) {
      if (!std::ifstream(*ca)) throw InvalidInput("--ca-cert: cannot read '" + *ca + "'");
      ::setenv("SSL_CERT_FILE", ca->c_str(), 1);  // read by every HttpClient of the run
    }
    server::load::Options o;
    o.url = opt->url;
    o.admin_token = opt->admin_token;
    o.participants = static_cast<int>(parse_integer("--participants", opt->participants, 1, 5000));
    o.duration_s = parse_number("--duration", opt->duration, 0, 86400);
    o.think_ms = parse_number("--think-ms", opt->think, 0, 600000);
    o.retry_s = parse_number("--retry", opt->retry, 0, 3600);
    o.seed = static_cast<std::uint64_t>(parse_integer("--seed", opt->seed, 0, 1L << 62));
    const study::Study st = study::load_study(opt->study);
    const auto report = server::load::run(st, o);
    std::vector<server::load::Check> checks;
    if (!opt->db.empty()) checks.push_back(server::load::check_database(opt->db, st, report.ledgers));
    checks.push_back(server::load::check_exports(opt->url, opt->admin_token, st, report.ledgers));
    bool ok = report.errors == 0;
    for (const auto& c : checks) ok = ok && c.ok();
    if (opt->json) {
      nlohmann::json doc = report.to_json();
      doc["participants"] = o.participants;
      doc["checks"] = nlohmann::json::array();
      for (const auto& c : checks) doc["checks"].push_back(c.to_json());
      doc["ok"] = ok;
      std::cout << doc.dump() << '\n';
    } else {
      print_report(report, o.participants);
      for (const auto& c : checks) print_check(c);
    }
    std::fflush(stdout);
    if (!ok) throw Error("loadtest: " + std::to_string(report.errors) + " errors or a failed check", ExitCode::failure);
  });
}

}  // namespace tava::cli

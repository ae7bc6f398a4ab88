// `tava serve`: the experiment server (libs/server) on a study, with its database (libs/store): a SQLite file,
// or a PostgreSQL URL shared by several `tava serve` processes.
#include <pthread.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "cli.hpp"
#include "tava/core/error.hpp"
#include "tava/server/http_server.hpp"
#include "tava/server/service.hpp"
#include "tava/store/open_store.hpp"
#include "tava/store/trial_store.hpp"
#include "tava/study/study.hpp"

namespace fs = std::filesystem;

namespace tava::cli {

namespace {

// The report of `tava report` over a data folder, run in-process through its command; returns report.html.
std::string report_html(const std::string& data_dir) {
  static std::mutex mutex;  // std::cout is redirected while the command runs
  std::lock_guard lock(mutex);
  CLI::App app;
  add_report_command(app);
  const std::string out = (fs::path(data_dir) / "report").string();
  std::vector<std::string> args{"report", "--data", data_dir, "--out", out, "--json"};
  std::reverse(args.begin(), args.end());  // CLI11 takes the vector form in reverse order
  std::ostringstream discard;
  std::streambuf* saved = std::cout.rdbuf(discard.rdbuf());
  try {
    app.parse(args);
  } catch (const std::exception& e) {
    std::cout.rdbuf(saved);
    throw InvalidInput(e.what());
  }
  std::cout.rdbuf(saved);
  std::ifstream in(fs::path(out) / "report.html", std::ios::binary);
  std::stringstream html;
  html << in.rdbuf();
  return html.str();
}

}  // namespace

void add_serve_command(CLI::App& app) {
  struct Options {
    std::string study, db = "tava.db", host = "127.0.0.1", port = "8080", web = "web", admin_token;
    std::vector<std::string> agent_keys;
    std::string agent_max_agents = "1000", agent_max_sites, enroll_rate = "30", enroll_burst = "30";
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("serve", "run the experiment server: the browser testbed, the admin dashboard and the agent API (docs/api.md)");
  cmd->add_option("--study", opt->study, "exp1, exp2, or a study file (.toml)")->required();
  cmd->add_option("--db", opt->db, "SQLite database file (created if missing; WAL, every answer on disk before it is acknowledged), or postgresql://USER@HOST:PORT/DB (several servers may share it)")->capture_default_str();
  cmd->add_option("--host", opt->host, "address to listen on (0.0.0.0: every interface)")->capture_default_str();
  cmd->add_option("--port", opt->port, "TCP port (0: any free port)")->capture_default_str();
  cmd->add_option("--web", opt->web, "folder of the browser testbed (participant/, admin/)")->capture_default_str();
  cmd->add_option("--admin-token", opt->admin_token, "admin token (default: $TAVA_ADMIN_TOKEN, else a new random one at every start)");
  cmd->add_option("--agent-key", opt->agent_keys, "a key the agent API accepts for creating agents (repeatable; 16+ printable characters, e.g. openssl rand -hex 16; also $TAVA_AGENT_KEYS, comma-separated; more keys on the admin page)");
  cmd->add_option("--agent-max-agents", opt->agent_max_agents, "agents each --agent-key key may create (also the default of keys made on the admin page)")->capture_default_str();
  cmd->add_option("--agent-max-sites", opt->agent_max_sites, "sites per agent of an --agent-key key (default: the study's sites per mission)");
  cmd->add_option("--enroll-rate", opt->enroll_rate, "enrolments per minute per client address (IPv6: per /64); 0: no limit (load tests)")->capture_default_str();
  cmd->add_option("--enroll-burst", opt->enroll_burst, "enrolments a client address may make at once before --enroll-rate applies")->capture_default_str();
  cmd->callback([opt] {
    const study::Study st = study::load_study(opt->study);
    const int port = static_cast<int>(parse_integer("--port", opt->port, 0, 65535));
    std::string admin = opt->admin_token;
    if (admin.empty()) {
      if (const char* env = std::getenv("TAVA_ADMIN_TOKEN")) admin = env;
    }
    if (!admin.empty() && admin.size() < 16) throw InvalidInput("--admin-token: needs at least 16 characters");
    server::ServiceOptions options;
    options.admin_token = admin;
    options.report = report_html;
    options.agent_keys = opt->agent_keys;
    if (const char* env = std::getenv("TAVA_AGENT_KEYS")) {
      std::stringstream list(env);
      for (std::string key; std::getline(list, key, ',');) {
        if (!key.empty()) options.agent_keys.push_back(key);
      }
    }
    for (std::size_t i = 0; i < options.agent_keys.size(); ++i) {
      const std::string& key = options.agent_keys[i];
      if (key.size() < 16 || key.size() > 200) {
        throw InvalidInput("--agent-key: key " + std::to_string(i + 1) + " has " + std::to_string(key.size()) +
                           " characters, needs 16 to 200 (e.g. openssl rand -hex 16)");
      }
      if (std::any_of(key.begin(), key.end(), [](unsigned char c) { return c <= 0x20 || c >= 0x7f; })) {
        throw InvalidInput("--agent-key: key " + std::to_string(i + 1) + " must be printable ASCII without spaces");
      }
    }
    options.agent_max_agents = static_cast<int>(parse_integer("--agent-max-agents", opt->agent_max_agents, 1, 1000000));
    if (!opt->agent_max_sites.empty()) {
      options.agent_max_sites = static_cast<int>(parse_integer("--agent-max-sites", opt->agent_max_sites, 1, 10000));
    }
    options.enroll_per_minute = parse_number("--enroll-rate", opt->enroll_rate, 0.0, 1e6);
    options.enroll_burst = static_cast<int>(parse_integer("--enroll-burst", opt->enroll_burst, 1, 1000000));
    const bool postgres = store::is_postgres_url(opt->db);
    const fs::path db(opt->db);
    if (!postgres && db.has_parent_path()) {
      std::error_code ec;
      fs::create_directories(db.parent_path(), ec);
      if (ec) throw Error(db.parent_path().string() + ": cannot create the folder (" + ec.message() + ")", 74);
    }
    auto store = store::open_store(opt->db);
    const std::string db_note = postgres ? "PostgreSQL " + store::redacted(opt->db) + " (schema " +
                                               std::to_string(store::schema_version()) + ")"
                                         : db.string() + " (schema " + std::to_string(store::schema_version()) +
                                               ", WAL, synchronous=FULL)";
    const std::size_t agent_keys = options.agent_keys.size();
    const std::string enroll_note = options.enroll_per_minute > 0
                                        ? opt->enroll_rate + " per minute per address, bursts of " + opt->enroll_burst
                                        : std::string("no limit (--enroll-rate 0)");
    server::Service service(st, *store, std::move(options));
    server::HttpServer http(service, {opt->host, port, opt->web, 32});

    // SIGINT/SIGTERM are taken by one thread that stops the server; every other thread blocks them.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    const int bound = http.bind();
    std::thread waiter([&] {
      int sig = 0;
      sigwait(&signals, &sig);
      std::cerr << "tava serve: stopping (" << (sig == SIGINT ? "SIGINT" : "SIGTERM") << ")\n";
      http.stop();
    });

    const std::string base = "http://" + (opt->host == "0.0.0.0" ? std::string("127.0.0.1") : opt->host) + ":" + std::to_string(bound);
    if (!fs::exists(fs::path(opt->web) / "participant" / "index.html")) {
      std::cout << "note: " << (fs::path(opt->web) / "participant" / "index.html").string()
                << " not found: the pages will answer 404 (the API works); run from the repository root or pass --web\n";
    }
    std::cout << "tava serve: study " << st.name << " (" << st.missions() << " missions x " << st.sites << " sites"
              << (st.testbed.pilot ? ", pilot" : "") << "), database " << db_note << "\n"
              << "participant link: " << base << "/s/" << st.name << "\n"
              << "  with Prolific:  " << base << "/s/" << st.name
              << "?PROLIFIC_PID={{%PROLIFIC_PID%}}&STUDY_ID={{%STUDY_ID%}}&SESSION_ID={{%SESSION_ID%}}\n"
              << "  pilot runs:     a pilot link of the admin page (Pilot links), " << base << "/s/" << st.name
              << "?pilot=<code>\n"
              << "admin link:       " << base << "/admin?token=" << service.admin_token() << "\n"
              << "agent API:        " << base << "/api/agent/sessions (docs/api.md) with an agent key: "
              << (agent_keys > 0 ? std::to_string(agent_keys) + " from --agent-key / $TAVA_AGENT_KEYS, more" : std::string("none given,"))
              << " on the admin page (Agent keys)\n"
              << "enrolment:        " << enroll_note << "; at most " << st.testbed.max_participants
              << " participants (max_participants)\n"
              << "Ctrl-C stops the server; every answer is already on disk.\n"
              << std::flush;
    http.run();
    pthread_kill(waiter.native_handle(), SIGTERM);  // wakes the waiter when run() ended for another reason
    waiter.join();
    std::cout << "tava serve: stopped\n";
  });
}

}  // namespace tava::cli

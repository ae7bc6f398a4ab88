// `tava serve`: the experiment server (libs/server) on a study, with its database (libs/store): a SQLite file,
// or a PostgreSQL URL shared by several `tava serve` processes.
#include <fcntl.h>
#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "cli.hpp"
#include "study_checks.hpp"
#include "tava/core/error.hpp"
#include "tava/core/layout.hpp"
#include "tava/protocol/protocol.hpp"
#include "tava/server/http_server.hpp"
#include "tava/server/service.hpp"
#include "tava/store/open_store.hpp"
#include "tava/store/trial_store.hpp"
#include "tava/study/study.hpp"

namespace fs = std::filesystem;

namespace tava::cli {

namespace {

// The transport's limits (HttpOptions), each an option with the safe default of http_server.hpp.
struct TransportOptions {
  server::HttpOptions d;  // the defaults
  std::string threads = std::to_string(d.threads), max_connections = std::to_string(d.max_connections),
              per_client = std::to_string(d.max_connections_per_client), header = std::to_string(d.max_header_bytes),
              body = std::to_string(d.max_body_bytes), depth = std::to_string(d.max_json_depth),
              request = seconds(d.request_timeout), idle = seconds(d.idle_timeout), write = seconds(d.write_timeout),
              per_64 = std::to_string(d.max_connections_per_64), per_24 = std::to_string(d.max_connections_per_24),
              handshake = seconds(d.tls_handshake_timeout), proxy_header = d.proxy_header;
  std::string tls_cert, tls_key, access_log, public_url;
  std::vector<std::string> trusted_proxies;

  static std::string seconds(std::chrono::milliseconds ms) {
    std::ostringstream out;
    out << static_cast<double>(ms.count()) / 1000.0;
    return out.str();
  }
  static std::chrono::milliseconds parse_seconds(const std::string& option, const std::string& text) {
    return std::chrono::milliseconds(static_cast<long>(parse_number(option, text, 0.1, 3600.0) * 1000.0 + 0.5));
  }

  void add_to(CLI::App* cmd) {
    const auto online = "Online (HTTPS, reverse proxy; docs/deploy.md)";
    cmd->add_option("--tls-cert", tls_cert, "HTTPS: the certificate chain (PEM file); with --tls-key")->group(online);
    cmd->add_option("--tls-key", tls_key, "HTTPS: the certificate's private key (PEM file)")->group(online);
    cmd->add_option("--trusted-proxy", trusted_proxies,
                    "ADDR[,ADDR]: reverse proxies whose --proxy-header names the client (ignored from anyone else)")
        ->delimiter(',')
        ->group(online);
    cmd->add_option("--proxy-header", proxy_header,
                    "x-forwarded-for or forwarded: the one header believed from a --trusted-proxy (the other is "
                    "ignored)")
        ->capture_default_str()
        ->group(online);
    cmd->add_option("--public-url", public_url,
                    "the address participants use (e.g. https://study.example.org): the printed links")
        ->group(online);
    cmd->add_option("--access-log", access_log,
                    "a file: one JSON line per request (client address, method, path without query, status, ms)")
        ->group(online);
    const auto group = "Limits (each request and connection; docs/api.md)";
    cmd->add_option("--threads", threads, "service threads: API calls at once (each may wait for the disk)")
        ->capture_default_str()
        ->group(group);
    cmd->add_option("--max-connections", max_connections, "open connections in all; more are refused at once with 503")
        ->capture_default_str()
        ->group(group);
    cmd->add_option("--max-connections-per-client", per_client,
                    "open connections from one client address; more are refused at once with 503")
        ->capture_default_str()
        ->group(group);
    cmd->add_option("--max-connections-per-64", per_64,
                    "open connections from one IPv6 /64; more are refused at once with 503 (0: no such cap)")
        ->capture_default_str()
        ->group(group);
    cmd->add_option("--max-connections-per-24", per_24,
                    "open connections from one IPv4 /24; more are refused at once with 503 (0: no such cap)")
        ->capture_default_str()
        ->group(group);
    cmd->add_option("--tls-handshake-timeout", handshake, "seconds a TLS handshake may take; slower: closed")
        ->capture_default_str()
        ->group(group);
    cmd->add_option("--max-header-bytes", header, "request line + headers; larger: 431")
        ->capture_default_str()
        ->group(group);
    cmd->add_option("--max-body-bytes", body, "request body, chunked or not; larger: 413")
        ->capture_default_str()
        ->group(group);
    cmd->add_option("--max-json-depth", depth, "nesting of arrays/objects in a JSON body; deeper: 400")
        ->capture_default_str()
        ->group(group);
    cmd->add_option("--request-timeout", request,
                    "seconds from a request's first byte to its last; slower: 408, closed")
        ->capture_default_str()
        ->group(group);
    cmd->add_option("--idle-timeout", idle, "seconds a keep-alive connection may wait for its next request")
        ->capture_default_str()
        ->group(group);
    cmd->add_option("--write-timeout", write, "seconds a client has to take a response")
        ->capture_default_str()
        ->group(group);
  }

  server::HttpOptions parse(const std::string& host, int port, const std::string& web) const {
    server::HttpOptions o;
    o.host = host;
    o.port = port;
    o.web_root = web;
    o.threads = static_cast<int>(parse_integer("--threads", threads, 1, 1024));
    o.max_connections = static_cast<std::size_t>(parse_integer("--max-connections", max_connections, 1, 1'000'000));
    o.max_connections_per_client =
        static_cast<std::size_t>(parse_integer("--max-connections-per-client", per_client, 1, 1'000'000));
    o.max_header_bytes = static_cast<std::size_t>(parse_integer("--max-header-bytes", header, 1024, 1 << 20));
    o.max_body_bytes = static_cast<std::size_t>(parse_integer("--max-body-bytes", body, 1024, 1L << 30));
    o.max_json_depth = static_cast<int>(parse_integer("--max-json-depth", depth, 2, 1000));
    o.request_timeout = parse_seconds("--request-timeout", request);
    o.idle_timeout = parse_seconds("--idle-timeout", idle);
    o.write_timeout = parse_seconds("--write-timeout", write);
    o.max_connections_per_64 =
        static_cast<std::size_t>(parse_integer("--max-connections-per-64", per_64, 0, 1'000'000));
    o.max_connections_per_24 =
        static_cast<std::size_t>(parse_integer("--max-connections-per-24", per_24, 0, 1'000'000));
    o.tls_handshake_timeout = parse_seconds("--tls-handshake-timeout", handshake);
    if (proxy_header != "x-forwarded-for" && proxy_header != "forwarded") {
      throw InvalidInput("--proxy-header: '" + proxy_header + "' is neither x-forwarded-for nor forwarded");
    }
    o.proxy_header = proxy_header;
    o.tls_cert = tls_cert;
    o.tls_key = tls_key;
    o.trusted_proxies = trusted_proxies;
    o.access_log = access_log;
    return o;
  }

  // The base of the printed links: --public-url, else the address listened on.
  std::string base_url(const std::string& host, int port) const {
    if (!public_url.empty()) {
      std::string u = public_url;
      while (!u.empty() && u.back() == '/') u.pop_back();
      if (u.rfind("http://", 0) != 0 && u.rfind("https://", 0) != 0) {
        throw InvalidInput("--public-url: '" + public_url + "' must start with https:// or http://");
      }
      return u;
    }
    const std::string shown = host == "0.0.0.0" ? std::string("127.0.0.1") : host == "::" ? std::string("[::1]") : host;
    return std::string(tls_cert.empty() ? "http://" : "https://") + shown + ":" + std::to_string(port);
  }
};

// The admin token of --admin-token-file: the file's first line; a missing file is created (mode 600, never
// replaced) holding 32 random hex digits.
std::string read_or_make_token(const std::string& path) {
  if (!fs::exists(path)) {
    std::ifstream urandom("/dev/urandom", std::ios::binary);
    unsigned char bytes[16];
    if (!urandom.read(reinterpret_cast<char*>(bytes), sizeof bytes)) {
      throw IoError("--admin-token-file: cannot read /dev/urandom");
    }
    std::string token;
    for (const unsigned char b : bytes) {
      token += "0123456789abcdef"[b >> 4];
      token += "0123456789abcdef"[b & 15];
    }
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    const std::string line = token + "\n";
    const bool ok =
        fd >= 0 && ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size()) && ::fsync(fd) == 0;
    if (fd >= 0) ::close(fd);
    if (!ok) throw IoError("--admin-token-file: cannot create '" + path + "' (" + std::strerror(errno) + ")");
    return token;
  }
  std::ifstream in(path);
  std::string token;
  if (!in || !std::getline(in, token)) {
    throw IoError("--admin-token-file: '" + path + "' cannot be read (" + std::strerror(errno) + ")");
  }
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ' || token.back() == '\t')) token.pop_back();
  if (token.size() < 16) {
    throw InvalidInput("--admin-token-file: the token in '" + path + "' has " + std::to_string(token.size()) +
                       " characters, needs at least 16 (e.g. openssl rand -hex 16)");
  }
  return token;
}

// Where the admin token came from, for the start-up lines (which never print the token itself).
std::string admin_token_source(const std::string& token, const std::string& file) {
  if (!token.empty()) return "of --admin-token";
  if (!file.empty()) return "in " + file;
  if (std::getenv("TAVA_ADMIN_TOKEN") != nullptr) return "of $TAVA_ADMIN_TOKEN";
  return "made at random for this run, not printed (keep one with --admin-token-file FILE)";
}

// The study link's query for Prolific: its recruitment keys (protocol.hpp) as Prolific's placeholders.
std::string prolific_query() {
  std::string out;
  for (const auto& k : protocol::kRecruitmentKeys) {
    if (k.platform != "prolific") continue;
    const std::string name(k.name);
    out += (out.empty() ? "?" : "&") + name + "={{%" + name + "%}}";
  }
  return out;
}

}  // namespace

void add_serve_command(CLI::App& app) {
  struct Options {
    std::vector<std::string> studies;
    std::string db = "tava.db", host = "127.0.0.1", port = "8080", web = "web", admin_token, admin_token_file;
    std::vector<std::string> agent_keys;
    std::string agent_max_agents = "1000", agent_max_sites, enroll_rate = "30", enroll_burst = "30";
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "serve", "run the experiment server: the browser testbed, the admin dashboard and the agent API (docs/api.md)");
  cmd->add_option("--study", opt->studies,
                  "exp1, exp2, or a study file (.toml); repeatable: each study at /s/<name> with its own Latin square, "
                  "caps, pilot links, agent keys, exports and report (a study new to the database is live; studies "
                  "added on the admin page are served again at every start; docs/api.md, \"Studies\")")
      ->required();
  cmd->add_option("--db", opt->db,
                  "SQLite database file (created if missing; WAL, every answer on disk before it is acknowledged), or "
                  "postgresql://USER@HOST:PORT/DB (several servers may share it)")
      ->capture_default_str();
  cmd->add_option("--host", opt->host, "address to listen on (0.0.0.0: every interface)")->capture_default_str();
  cmd->add_option("--port", opt->port, "TCP port (0: any free port)")->capture_default_str();
  cmd->add_option("--web", opt->web, "folder of the browser testbed (participant/, admin/)")->capture_default_str();
  cmd->add_option("--admin-token", opt->admin_token,
                  "admin token (default: --admin-token-file, else $TAVA_ADMIN_TOKEN, else a new random one at every "
                  "start); never printed");
  cmd->add_option("--admin-token-file", opt->admin_token_file,
                  "file holding the admin token (16+ characters; a missing file is created with a new random token, "
                  "mode 600): the start-up lines name the file, never the token");
  cmd->add_option("--agent-key", opt->agent_keys,
                  "a key the agent API accepts for creating agents (repeatable; 16+ printable characters, e.g. openssl "
                  "rand -hex 16; also $TAVA_AGENT_KEYS, comma-separated; more keys on the admin page)");
  cmd->add_option("--agent-max-agents", opt->agent_max_agents,
                  "agents each --agent-key key may create (also the default of keys made on the admin page)")
      ->capture_default_str();
  cmd->add_option("--agent-max-sites", opt->agent_max_sites,
                  "sites per agent of an --agent-key key (default: the study's sites per mission)");
  cmd->add_option("--enroll-rate", opt->enroll_rate,
                  "enrolments per minute per client address (IPv6: per /64); 0: no limit (load tests)")
      ->capture_default_str();
  cmd->add_option("--enroll-burst", opt->enroll_burst,
                  "enrolments a client address may make at once before --enroll-rate applies")
      ->capture_default_str();
  auto transport = std::make_shared<TransportOptions>();
  transport->add_to(cmd);
  cmd->callback([opt, transport] {
    // SIGINT/SIGTERM are taken by one thread that stops the server; every other thread (the store's, the
    // server's, started below) inherits this mask and blocks them.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    std::vector<study::Study> given;
    for (const auto& spec : opt->studies) {
      given.push_back(study::load_study(spec));
      for (std::size_t k = 0; k + 1 < given.size(); ++k) {
        if (given[k].name == given.back().name)
          throw InvalidInput("--study: '" + spec + "' is a second study named '" + given.back().name +
                             "' (each study needs its own name)");
      }
    }
    const int port = static_cast<int>(parse_integer("--port", opt->port, 0, 65535));
    const server::HttpOptions http_options = transport->parse(opt->host, port, opt->web);
    (void)transport->base_url(opt->host, port);  // --public-url checked before anything starts
    std::string admin = opt->admin_token.empty() && !opt->admin_token_file.empty()
                            ? read_or_make_token(opt->admin_token_file)
                            : opt->admin_token;
    if (admin.empty()) {
      if (const char* env = std::getenv("TAVA_ADMIN_TOKEN")) admin = env;
    }
    server::ServiceOptions options;
    options.admin_token = admin;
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
      options.agent_max_sites =
          static_cast<int>(parse_integer("--agent-max-sites", opt->agent_max_sites, 1, layout_range::kMaxSites));
    }
    options.enroll_per_minute = parse_number("--enroll-rate", opt->enroll_rate, 0.0, 1e6);
    options.enroll_burst = static_cast<int>(parse_integer("--enroll-burst", opt->enroll_burst, 1, 1000000));
    const bool postgres = store::is_postgres_url(opt->db);
    const fs::path db(opt->db);
    if (!postgres && db.has_parent_path()) {
      std::error_code ec;
      fs::create_directories(db.parent_path(), ec);
      if (ec)
        throw Error(db.parent_path().string() + ": cannot create the folder (" + ec.message() + ")", ExitCode::io);
    }
    auto store = store::open_store(opt->db);
    const std::string db_note =
        postgres
            ? "PostgreSQL " + store::redacted(opt->db) + " (schema " + std::to_string(store::schema_version()) + ")"
            : db.string() + " (schema " + std::to_string(store::schema_version()) + ", WAL, synchronous=FULL)";
    const std::size_t agent_keys = options.agent_keys.size();
    const std::string enroll_note = options.enroll_per_minute > 0
                                        ? opt->enroll_rate + " per minute per address, bursts of " + opt->enroll_burst
                                        : std::string("no limit (--enroll-rate 0)");
    server::Studies studies(*store, std::move(options));
    for (const auto& st : given) studies.add(st);
    const auto stored = studies.add_stored();
    server::HttpServer http(studies, http_options);

    const int bound = http.bind();
    std::thread waiter([&] {
      int sig = 0;
      sigwait(&signals, &sig);
      std::cerr << "tava serve: stopping (" << (sig == SIGINT ? "SIGINT" : "SIGTERM") << ")\n";
      http.stop();
    });

    const std::string base = transport->base_url(opt->host, bound);
    if (!fs::exists(fs::path(opt->web) / "participant" / "index.html")) {
      std::cout
          << "note: " << (fs::path(opt->web) / "participant" / "index.html").string()
          << " not found: the pages will answer 404 (the API works); run from the repository root or pass --web\n";
    }
    for (server::Service* s : studies.all()) {
      const study::Study& st = s->experiment().study();
      const bool from_admin = std::find(stored.begin(), stored.end(), st.name) != stored.end();
      std::cout << "tava serve: study " << st.name << " (" << st.missions() << " missions x " << st.sites << " sites"
                << (st.testbed.pilot ? ", pilot" : "") << "; " << server::to_string(s->state()) << ", version "
                << s->version() << (from_admin ? ", added on the admin page" : "") << ")\n"
                << "participant link: " << base << "/s/" << st.name << "\n"
                << "  with Prolific:  " << base << "/s/" << st.name << prolific_query() << "\n"
                << "  pilot runs:     a pilot link of the admin page (Pilot links), " << base << "/s/" << st.name
                << "?pilot=<code>\n"
                << "enrolment:        at most " << st.testbed.max_participants << " participants (max_participants)\n";
    }
    std::cout << "database:         " << db_note << "\n"
              << "admin page:       " << base << "/admin?login=" << studies.accounts().make_login_link()
              << " (one-time login link: opens once, within "
              << std::chrono::duration_cast<std::chrono::minutes>(server::Accounts::kLoginLinkLifetime).count()
              << " min; accounts: tava accounts --help)\n"
              << "admin token:      " << admin_token_source(opt->admin_token, opt->admin_token_file)
              << " (scripts: Authorization: Bearer, owner rights)\n"
              << "agent API:        " << base << "/api/agent/sessions (docs/api.md) with an agent key: "
              << (agent_keys > 0 ? std::to_string(agent_keys) + " from --agent-key / $TAVA_AGENT_KEYS, more"
                                 : std::string("none given,"))
              << " on the admin page (Agent keys)\n"
              << "enrolment rate:   " << enroll_note << "\n"
              << "limits:           " << http_options.max_connections << " connections ("
              << http_options.max_connections_per_client << " per client address), headers "
              << http_options.max_header_bytes << " B, bodies " << http_options.max_body_bytes << " B, JSON depth "
              << http_options.max_json_depth << ", a request within "
              << TransportOptions::seconds(http_options.request_timeout) << " s (see --help)\n"
              << "Ctrl-C stops the server; every answer is already on disk.\n";
    for (server::Service* s : studies.all()) {
      const study::Study& st = s->experiment().study();
      std::string placeholders;
      for (const auto& q : st.questionnaires) {
        if (q.placeholder) placeholders += (placeholders.empty() ? "" : ", ") + q.id;
      }
      if (!placeholders.empty()) {
        std::cout << "note: " << st.name
                  << ": questionnaires with placeholder texts (not the published wording; replace them in the "
                     "study file before a real study, docs/questionnaires.md): "
                  << placeholders << "\n";
      }
      print_study_checks(std::cout, st);
    }
    std::cout << std::flush;
    http.run();
    pthread_kill(waiter.native_handle(), SIGTERM);  // wakes the waiter when run() ended for another reason
    waiter.join();
    std::cout << "tava serve: stopped\n";
  });
}

}  // namespace tava::cli

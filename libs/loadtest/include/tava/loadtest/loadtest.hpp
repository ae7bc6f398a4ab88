// The load generator of `tava loadtest`: N concurrent simulated participants (libs/sim: their truth, trust
// draws and choices) playing whole studies through the real HTTP API (HttpClient, keep-alive, one thread and
// one connection per participant), with per-request-type latencies; then a check that the database holds
// exactly the rows the participants were acknowledged for (no row lost, none stored twice, everyone at the
// step of their last acknowledged answer), read through a TrialStore opened read-only (SQLite file or PostgreSQL
// URL) or from the admin CSV exports.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tava/protocol/protocol.hpp"
#include "tava/study/study.hpp"

namespace tava::server::load {

struct Options {
  std::string url;          // http://host:port of a running `tava serve` on the same study
  int participants = 10;    // concurrent participants (one thread and one keep-alive connection each)
  double duration_s = 0.0;  // 0: each plays the whole study once; > 0: new participants until then
  double think_ms = 0.0;    // mean pause before every request (uniform in [0, 2 × mean])
  double retry_s = 0.0;     // how long a request is re-sent while the server gives no answer (0: an error)
  std::uint64_t seed = 1;
  std::string run_id;  // prefix of the participants' PROLIFIC_PIDs; empty: a random one
  // The server's admin token: the participants enrol with it as source = "loadtest" (left out of the exports
  // unless asked for); empty: as human participants (the tests' own servers).
  std::string admin_token;
  std::atomic<bool>* stop = nullptr;          // optional: set to end the run between requests
  std::atomic<long>* acknowledged = nullptr;  // optional: counts the answered (HTTP 200) requests as they come
};

// What the server acknowledged (HTTP 200) to one simulated participant.
struct Ledger {
  std::string pid, id, token;
  bool enrolled = false;
  std::set<std::string> answers;  // the kinds of the once-only answers (protocol.hpp answer_kind)
  std::map<int, std::pair<std::vector<double>, double>> missions;  // position → (preference weights, initial_trust)
  struct Site {
    int action = 0;
    std::optional<double> trust_report;
  };
  std::map<std::pair<int, int>, Site> trials;  // (mission, site) → the answers
  std::string step{to_string(protocol::kEnrolled.step)};
  int mission = 0, site = 0;
  std::map<std::string, int> items;  // answer kind (mission starts: "start-<m>") → questionnaire items it stored
  [[nodiscard]] int questionnaire_items() const;  // of the acknowledged answers
};

struct LatencyStats {
  std::string kind;
  long count = 0;
  double p50_ms = 0, p95_ms = 0, p99_ms = 0, max_ms = 0, mean_ms = 0;
};

struct Report {
  double wall_s = 0;
  long requests = 0, errors = 0, transport_failures = 0, resume_checks = 0;
  int participants_started = 0, participants_done = 0;
  std::vector<LatencyStats> latency;       // per request type, then "answers" (every POST) and "all"
  std::vector<std::string> error_samples;  // the first few errors
  std::vector<Ledger> ledgers;
  [[nodiscard]] nlohmann::json to_json() const;
};

// Runs the load. Throws InvalidInput for a bad URL, Error when the server does not serve `study`.
Report run(const study::Study& study, const Options& options);

struct Check {
  std::string source;  // "database <path>" or "admin exports"
  long participants = 0, trials = 0, reports = 0, missions = 0, items = 0;
  std::vector<std::string> problems;  // empty: exactly the acknowledged rows
  [[nodiscard]] bool ok() const { return problems.empty(); }
  [[nodiscard]] nlohmann::json to_json() const;
};

// Opens the store of `db` (a SQLite file or a PostgreSQL URL, as `tava serve --db`) read-only and compares
// every participant's rows with its ledger (the once-only answers: the kinds protocol.hpp knows).
Check check_database(const std::string& db, const study::Study& study, const std::vector<Ledger>& ledgers);
// The same through GET /api/admin/export/{trials,missions,questionnaires}.csv and /api/admin/participants.
Check check_exports(const std::string& url, const std::string& admin_token, const study::Study& study,
                    const std::vector<Ledger>& ledgers);

}  // namespace tava::server::load

// Reliability: the server killed with SIGKILL in the middle of a load and restarted (the clients re-send what
// got no answer; nothing acknowledged is lost, nothing is stored twice, everyone resumes where they were);
// a locked database and a full disk answer 503 and corrupt nothing.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "harness.hpp"
#include "tava/loadtest/loadtest.hpp"

using namespace harness;

namespace {

// The server as a child process (this executable with --serve-child), so it can be SIGKILLed.
class ChildServer {
 public:
  ChildServer(const TempDir& dir, int port, int sites) {
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe");
    const std::string db = dir.db(), p = std::to_string(port), web = dir.web(), s = std::to_string(sites);
    pid_ = ::fork();  // the load's threads run on: only async-signal-safe calls until exec
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      ::close(out[0]);
      ::close(out[1]);
      ::execl("/proc/self/exe", "tava_server_tests", "--serve-child", db.c_str(), p.c_str(), web.c_str(), s.c_str(),
              nullptr);
      ::_exit(127);
    }
    ::close(out[1]);
    std::string line;
    char c = 0;
    while (::read(out[0], &c, 1) == 1 && c != '\n') line += c;
    ::close(out[0]);
    if (line.rfind("PORT ", 0) != 0) throw std::runtime_error("the server child did not start: '" + line + "'");
    port_ = std::stoi(line.substr(5));
  }
  ~ChildServer() { kill(SIGKILL); }
  void kill(int sig) {
    if (pid_ <= 0) return;
    ::kill(pid_, sig);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  [[nodiscard]] int port() const { return port_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
};

}  // namespace

TEST(Reliability, SigkillInTheMiddleOfALoadLosesNothingAcknowledged) {
  TempDir dir;
  const int sites = 6, participants = 24;
  const auto study = short_study(sites);
  auto server = std::make_unique<ChildServer>(dir, 0, sites);
  const int port = server->port();

  std::atomic<long> acknowledged{0};
  tava::server::load::Options o;
  o.url = "http://127.0.0.1:" + std::to_string(port);
  o.participants = participants;
  o.think_ms = 4;  // spreads the load over a few seconds, so the kills land in the middle of it
  o.retry_s = 30;  // the clients keep re-sending while the server is down
  o.seed = 7;
  o.acknowledged = &acknowledged;
  const long per_participant = 1 + 3 + 3 * (1 + 3 * sites + 1) + 1;
  const long total = per_participant * participants;

  tava::server::load::Report report;
  std::thread load([&] { report = tava::server::load::run(study, o); });
  int kills = 0;
  for (const double at : {0.25, 0.6}) {
    while (acknowledged < static_cast<long>(at * static_cast<double>(total)) && acknowledged < total) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (acknowledged >= total) break;
    server->kill(SIGKILL);  // in the middle of transactions, replies and fsyncs
    ++kills;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // clients find nobody listening
    server = std::make_unique<ChildServer>(dir, port, sites);
  }
  load.join();
  EXPECT_EQ(kills, 2) << "the load ended before the server could be killed twice";
  EXPECT_EQ(report.errors, 0) << (report.error_samples.empty() ? "" : report.error_samples[0]);
  EXPECT_GT(report.transport_failures, 0) << "the kills interrupted requests";
  EXPECT_GT(report.resume_checks, 0) << "interrupted participants checked where the server had them";
  EXPECT_EQ(report.participants_done, participants);
  ASSERT_EQ(report.ledgers.size(), static_cast<std::size_t>(participants));

  // Every acknowledged row is there, exactly once; nothing else is.
  const auto db = tava::server::load::check_database(dir.db(), study, report.ledgers);
  EXPECT_TRUE(db.ok()) << (db.problems.empty() ? "" : db.problems[0]);
  EXPECT_EQ(db.participants, participants);
  EXPECT_EQ(db.reports, static_cast<long>(participants) * 3 * sites);
  const auto exports = tava::server::load::check_exports(o.url, kAdmin, study, report.ledgers);
  EXPECT_TRUE(exports.ok()) << (exports.problems.empty() ? "" : exports.problems[0]);
  server->kill(SIGTERM);
}

namespace {

std::string scalar(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) != SQLITE_OK)
    return std::string("error: ") + sqlite3_errmsg(db);
  std::string out;
  if (sqlite3_step(st) == SQLITE_ROW && sqlite3_column_text(st, 0) != nullptr)
    out = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
  sqlite3_finalize(st);
  return out;
}

void start_mission(const Server& s, const std::string& token) {
  ASSERT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
  ASSERT_EQ(s.post("/api/demographics", token, demographics()).status, 200);
  ASSERT_EQ(s.post("/api/instructions", token, {{"comprehension", comprehension_answers()}}).status, 200);
  ASSERT_EQ(s.post("/api/missions/1/start", token, {{"preference_health", 0.5}, {"initial_trust", 0.5}}).status, 200);
}

}  // namespace

TEST(Reliability, LockedDatabaseAnswers503AndChangesNothing) {
  TempDir dir;
  Server s(dir);
  const std::string token = s.post("/api/studies/test-study/enroll", "", Json::object()).json["token"];
  start_mission(s, token);
  const std::string before = s.get("/api/state", token).text;

  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(dir.db().c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr),
            SQLITE_OK);  // another writer holds the lock
  const Reply locked = s.post("/api/missions/1/sites/1/choice", token, {{"action", 1}, {"decision_ms", 100}});
  EXPECT_EQ(locked.status, 503) << locked.text;
  EXPECT_EQ(locked.json.value("code", ""), "store_unavailable");
  EXPECT_EQ(s.post("/api/studies/test-study/enroll", "", Json::object()).status, 503);
  EXPECT_EQ(s.get("/api/state", token).text, before) << "reads go on; nothing was stored";
  ASSERT_EQ(sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);

  const Reply retry = s.post("/api/missions/1/sites/1/choice", token, {{"action", 1}, {"decision_ms", 100}});
  EXPECT_EQ(retry.status, 200) << retry.text;
  EXPECT_FALSE(retry.json.contains("repeated")) << "the refused answer had not been stored";
  EXPECT_EQ(s.post("/api/missions/1/sites/1/trust", token, {{"trust_report", 0.6}}).status, 200);
  EXPECT_EQ(scalar(other, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(scalar(other, "SELECT COUNT(*) FROM trials"), "1");
  EXPECT_EQ(scalar(other, "SELECT COUNT(*) FROM participants"), "1");
  sqlite3_close(other);
}

namespace {
std::atomic<sqlite3*> g_captured{nullptr};
int capture_connection(sqlite3* db, const char**, const sqlite3_api_routines*) {
  sqlite3* expected = nullptr;
  g_captured.compare_exchange_strong(expected, db);
  return SQLITE_OK;
}
}  // namespace

TEST(Reliability, FullDiskAnswers503AndCorruptsNothing) {
  TempDir dir;
  // The server's own connection, caught as it is opened, to cap the database size (PRAGMA max_page_count:
  // writes past it fail with SQLITE_FULL, as on a full disk).
  g_captured = nullptr;
  sqlite3_auto_extension(reinterpret_cast<void (*)()>(capture_connection));
  Server s(dir);
  sqlite3_cancel_auto_extension(reinterpret_cast<void (*)()>(capture_connection));
  sqlite3* server_db = g_captured.load();
  ASSERT_NE(server_db, nullptr);

  const std::string token = s.post("/api/studies/test-study/enroll", "", Json::object()).json["token"];
  start_mission(s, token);
  const std::string pages = scalar(server_db, "PRAGMA page_count");
  ASSERT_EQ(scalar(server_db, "PRAGMA max_page_count = " + pages), pages);

  // Participants keep answering until the disk is "full".
  std::vector<std::string> tokens;
  Reply refused;
  std::string state_before;
  for (int i = 0; i < 400 && refused.status != 503; ++i) {
    const std::string before =
        s.store->participants("test-study").size() > 0 ? s.get("/api/admin/participants", kAdmin).text : "";
    refused = s.post("/api/studies/test-study/enroll", "",
                     {{"recruitment", {{"PROLIFIC_PID", "filler-" + std::to_string(i) + std::string(100, 'x')}}}});
    if (refused.status == 200)
      tokens.push_back(refused.json["token"]);
    else
      state_before = before;
  }
  ASSERT_EQ(refused.status, 503) << refused.text;
  EXPECT_EQ(refused.json.value("code", ""), "store_unavailable");
  EXPECT_NE(refused.json.value("error", "").find("not stored"), std::string::npos) << refused.text;
  EXPECT_EQ(s.get("/api/admin/participants", kAdmin).text, state_before) << "the refused enrolment left nothing";
  const Reply choice = s.post("/api/missions/1/sites/1/choice", token, {{"action", 0}, {"decision_ms", 100}});
  const std::string participant_state = s.get("/api/state", token).text;
  if (choice.status == 503) {
    EXPECT_NE(participant_state.find("\"step\":\"site\""), std::string::npos);
  }
  EXPECT_EQ(scalar(server_db, "PRAGMA integrity_check"), "ok");

  // Space again: the same requests now succeed, and the data are whole.
  scalar(server_db, "PRAGMA max_page_count = 1073741823");
  EXPECT_EQ(s.post("/api/studies/test-study/enroll", "", {{"recruitment", {{"PROLIFIC_PID", "after-full"}}}}).status,
            200);
  const Reply again = s.post("/api/missions/1/sites/1/choice", token, {{"action", 0}, {"decision_ms", 100}});
  EXPECT_EQ(again.status, 200) << again.text;
  EXPECT_EQ(s.post("/api/missions/1/sites/1/trust", token, {{"trust_report", 0.5}}).status, 200);
  EXPECT_EQ(s.get("/api/state", token).json["site"], 2);
  EXPECT_EQ(scalar(server_db, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(s.store->participants("test-study").size(), 1u + tokens.size() + 1u);
  for (const auto& t : tokens) EXPECT_EQ(s.get("/api/state", t).status, 200);
}

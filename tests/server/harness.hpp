// Shared pieces of the server tests (API, security, reliability): a temporary folder (a database on either
// store — tests/support/test_database.hpp — and a web root with a secret beside it), the short study, an
// in-process server on a free loopback port, the participant's first answers, and raw HTTP over a socket (for
// requests an HTTP client library would normalise or refuse to send).
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "tava/loadtest/http_client.hpp"
#include "tava/server/http_server.hpp"
#include "tava/server/service.hpp"
#include "tava/store/open_store.hpp"
#include "tava/store/trial_store.hpp"
#include "tava/study/study.hpp"
#include "temp_dir.hpp"
#include "test_database.hpp"

namespace harness {

namespace fs = std::filesystem;
using tava::server::Json;
using tava::test::Backend;

inline const std::string kAdmin = "admin-token-for-the-tests-0123456789";
// The agent key of the test servers (as `tava serve --agent-key`): agent creation needs one.
inline const std::string kAgentKey = "agent-key-for-the-tests-0123456789";

// The test's temporary folder (tests/support/temp_dir.hpp) with a web root, a secret beside it and a database.
// Members go in reverse order: the database (a PostgreSQL schema) before the folder.
struct TempDir {
  tava::test::TempDir folder{"tava-harness"};
  fs::path path = folder.path();
  std::unique_ptr<tava::test::TestDatabase> database;
  explicit TempDir(Backend backend = Backend::sqlite) {
    fs::create_directories(path / "web" / "participant");
    fs::create_directories(path / "web" / "admin");
    std::ofstream(path / "web" / "participant" / "index.html") << "<!doctype html><title>participant</title>";
    std::ofstream(path / "web" / "admin" / "index.html") << "<!doctype html><title>admin</title>";
    std::ofstream(path / "web" / "participant" / "app.js") << "console.log('hi');";
    std::ofstream(path / "secret.txt") << "TOP-SECRET outside the web root";
    database = std::make_unique<tava::test::TestDatabase>(backend, path);
  }
  // The --db of the test: a SQLite file in the folder, or a PostgreSQL URL of a fresh schema.
  [[nodiscard]] std::string db() const { return database->location(); }
  [[nodiscard]] std::string web() const { return (path / "web").string(); }
};

inline tava::study::Study short_study(int sites = 3) {
  auto s = tava::study::preset("exp2");
  s.name = "test-study";
  s.sites = sites;
  s.layout.sites = sites;
  s.testbed.completion_url = "https://example.org/complete?cc=TEST";
  // No real waits: the tests about the waits set their own (short ones).
  s.testbed.deploy_wait_s = 0.0;
  s.testbed.search_wait_s = 0.0;
  return s;
}

struct Reply {
  int status = 0;
  Json json;
  std::string text, content_type;
};

// store → service → HTTP on 127.0.0.1:<free port>; destroyed in reverse order.
struct Server {
  std::unique_ptr<tava::store::TrialStore> store;
  std::unique_ptr<tava::server::Studies> studies;
  tava::server::Service* service = nullptr;  // the study given (more: studies->add)
  std::unique_ptr<tava::server::HttpServer> http;
  std::unique_ptr<tava::server::HttpClient> client;
  std::string last_report_header;  // the header of the missions table the last report was given

  // `transport`: the HTTP limits (its host, port and web root are the test's).
  Server(const TempDir& dir, const tava::study::Study& study, tava::server::HttpOptions transport,
         bool stub_report = true)
      : Server(dir, study, {}, std::move(transport), stub_report) {}
  // `configure` may change the service's options; by default the enrolment rate limit is off (the tests enrol
  // many participants from 127.0.0.1) and kAgentKey is the one agent key. `stub_report`: the report is a
  // stand-in that records what it was given; false: libs/report's, as `tava serve` has it.
  explicit Server(const TempDir& dir, const tava::study::Study& study = short_study(),
                  const std::function<void(tava::server::ServiceOptions&)>& configure = {},
                  tava::server::HttpOptions transport = {.threads = 8}, bool stub_report = true) {
    store = tava::store::open_store(dir.db());
    tava::server::ServiceOptions options;
    options.admin_token = kAdmin;
    options.enroll_per_minute = 0;
    options.agent_keys = {kAgentKey};
    if (stub_report)
      options.report = [this](const tava::report::Tables& tables) {
        last_report_header.clear();
        for (const auto& column : tables.missions.header())
          last_report_header += (last_report_header.empty() ? "" : ",") + column;
        const int files =
            1 + tables.trials.has_value() + tables.questionnaires.has_value() + tables.participants.has_value();
        return "<html>report over " + std::to_string(files) + " files</html>";
      };
    if (configure) configure(options);
    studies = std::make_unique<tava::server::Studies>(*store, options);
    service = &studies->add(study);
    transport.host = "127.0.0.1";
    transport.port = 0;
    transport.web_root = dir.web();
    http = std::make_unique<tava::server::HttpServer>(*studies, transport);
    http->start();
    client = std::make_unique<tava::server::HttpClient>(url(), 60.0);
  }
  ~Server() {
    client.reset();
    http.reset();
    studies.reset();
    store.reset();
  }
  [[nodiscard]] std::string url() const { return "http://127.0.0.1:" + std::to_string(http->port()); }
  // `tab`: sent as the Tava-Tab header when not empty.
  [[nodiscard]] Reply call(const std::string& method, const std::string& path, const std::string& token = "",
                           const std::string& body = "", const std::string& tab = "") const {
    const tava::server::HttpReply r =
        method == "GET" ? client->get(path, token, tab) : client->post(path, token, body, tab);
    Reply out{r.status, Json(), r.body, r.content_type};
    if (r.content_type.rfind("application/json", 0) == 0) out.json = Json::parse(r.body, nullptr, false);
    return out;
  }
  [[nodiscard]] Reply get(const std::string& path, const std::string& token = "") const {
    return call("GET", path, token);
  }
  [[nodiscard]] Reply post(const std::string& path, const std::string& token, const Json& body,
                           const std::string& tab = "") const {
    return call("POST", path, token, body.dump(), tab);
  }
  [[nodiscard]] std::string csv(const std::string& file, bool pilot = false) const {
    return get("/api/admin/export/" + file + (pilot ? "?pilot=1" : ""), kAdmin).text;
  }
};

// The code of a new pilot link of the admin page.
inline std::string pilot_code(const Server& s, const std::string& label = "tests") {
  const Reply r = s.post("/api/admin/pilot-links", kAdmin, {{"label", label}});
  EXPECT_EQ(r.status, 201) << r.text;
  return r.json.value("code", "");
}

// Sends `request` as is over a new connection to 127.0.0.1:port and returns everything the server sent back;
// from the source address `from` (any of 127.0.0.0/8: another client to the server) when given.
inline std::string raw_http(int port, const std::string& request, const std::string& from = "") {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (!from.empty()) {
    sockaddr_in source{};
    source.sin_family = AF_INET;
    ::inet_pton(AF_INET, from.c_str(), &source.sin_addr);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&source), sizeof source) != 0) {
      ::close(fd);
      return "";
    }
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return "";
  }
  timeval tv{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  std::size_t sent = 0;
  while (sent < request.size()) {
    const auto n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may close early (a refused body): read its answer anyway
    sent += static_cast<std::size_t>(n);
  }
  std::string out;
  char buf[65536];
  for (;;) {
    const auto n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
    // Done once the headers and Content-Length bytes of body are in (the server may keep the connection).
    const auto end = out.find("\r\n\r\n");
    if (end == std::string::npos) continue;
    std::string head = out.substr(0, end);
    for (auto& ch : head) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    const auto cl = head.find("\r\ncontent-length:");
    if (cl != std::string::npos && out.size() >= end + 4 + std::stoul(head.substr(cl + 17))) break;
  }
  ::close(fd);
  return out;
}

// The status code of a raw response ("HTTP/1.1 404 Not Found…" → 404), 0 if none.
inline int raw_status(const std::string& response) {
  if (response.rfind("HTTP/1.", 0) != 0 || response.size() < 12) return 0;
  return std::stoi(response.substr(9, 3));
}

// A new participant of test-study; their token.
inline std::string enroll_token(const Server& s, const Json& recruitment = Json::object()) {
  const Reply r = s.post("/api/studies/test-study/enroll", "", {{"recruitment", recruitment}});
  EXPECT_EQ(r.status, 200) << r.text;
  return r.json.value("token", "");
}

// The pre-experiment questionnaires of the presets' battery (docs/questionnaires.md), answered.
inline const Json& demographics() {
  static const Json d = {{"demographics",
                          {{"age", 23},
                           {"gender", "Woman"},
                           {"department", "Engineering"},
                           {"nationality", "Dutch"},
                           {"video_game_frequency", "About once a week"},
                           {"video_game_skill", "Moderately skilled"},
                           {"ai_familiarity", "Slightly familiar"}}},
                         {"ipip", {1, 2, 3, 4, 5, 5, 4, 3, 2, 1, 1, 2, 3, 4, 5, 5, 4, 3, 2, 1}},
                         {"propensity", {4, 2, 4, 3, 4, 2}}};
  return d;
}
inline Json comprehension_answers() {
  Json a = Json::object();
  for (const auto& q : short_study().testbed.comprehension) a[q.id] = q.answer;
  return a;
}
// Consent, demographics and the comprehension check: the participant is at the start of mission 1.
inline void pass_intro(const Server& s, const std::string& token) {
  ASSERT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
  ASSERT_EQ(s.post("/api/demographics", token, demographics()).status, 200);
  ASSERT_EQ(s.post("/api/instructions", token, {{"comprehension", comprehension_answers()}}).status, 200);
}

}  // namespace harness

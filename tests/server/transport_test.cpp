// The transport under attack: the real bytes of each attack of issue 10 over loopback, and what the server does
// (the status it answers, that it stays up, that a real participant is served meanwhile, what it costs).
// "Another client" is another loopback source address (127.0.0.2, …), so per-client limits can be tested here.
#include <gtest/gtest.h>
#include <httplib.h>
#include <poll.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "harness.hpp"
#include "raw_connection.hpp"

using namespace harness;
using Clock = std::chrono::steady_clock;

namespace {

using Raw = tava::test::RawConnection;  // tests/support/raw_connection.hpp

std::string body_of(const std::string& raw) {
  const auto end = raw.find("\r\n\r\n");
  return end == std::string::npos ? "" : raw.substr(end + 4);
}

std::string post(const std::string& path, const std::string& body, const std::string& extra = "") {
  return "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n" + extra +
         "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

std::string enroll(const Server& s) {
  const Reply r = s.post("/api/studies/test-study/enroll", "", Json::object());
  EXPECT_EQ(r.status, 200) << r.text;
  return r.json.value("token", "");
}

bool alive(const Server& s) {
  return s.get("/api/health").status == 200;
}

// True as soon as `condition` holds, false if it still does not after 3 s.
template <class F>
bool eventually(const F& condition) {
  const auto until = Clock::now() + std::chrono::seconds(3);
  while (!condition()) {
    if (Clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// Raises this process's open-file limit to its hard limit; returns the limit now in force.
std::size_t raise_fd_limit() {
  rlimit l{};
  getrlimit(RLIMIT_NOFILE, &l);
  l.rlim_cur = l.rlim_max;
  setrlimit(RLIMIT_NOFILE, &l);
  getrlimit(RLIMIT_NOFILE, &l);
  return static_cast<std::size_t>(l.rlim_cur);
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e6;
}

}  // namespace

// Row 1: ≈ 70,000 nested '[' in one unauthenticated POST killed the process (stack overflow).
TEST(Transport, DeeplyNestedJsonIsRefusedBeforeParsingAndTheServerLives) {
  TempDir dir;
  Server s(dir);
  const std::string token = enroll(s);
  const std::string deep = "{\"recruitment\": " + std::string(70000, '[') + std::string(70000, ']') + "}";
  const std::string objects = [] {
    std::string t;
    for (int i = 0; i < 50000; ++i) t += "{\"a\":";
    return t + "1" + std::string(50000, '}');
  }();
  for (const auto& path : {"/api/studies/test-study/enroll", "/api/agent/sessions", "/api/consent",
                           "/api/missions/1/sites/1/choice", "/api/admin/participants/p00001/exclude"}) {
    for (const auto& body : {deep, objects}) {
      Raw c(s.http->port());
      // an admin route admits its caller first: the admin token there
      const bool admin = std::string(path).rfind("/api/admin/", 0) == 0;
      ASSERT_TRUE(c.send(post(path, body, "Authorization: Bearer " + (admin ? kAdmin : token) + "\r\n")));
      const std::string r = c.response();
      EXPECT_EQ(raw_status(r), 400) << path << ": " << r.substr(0, 300);
      EXPECT_NE(body_of(r).find("nested deeper than 32 levels"), std::string::npos) << body_of(r);
      ASSERT_TRUE(alive(s)) << "after " << path;
    }
  }
  // 32 levels are fine JSON (an unknown key then, but parsed).
  const std::string ok = "{\"accept\": true, \"x\": " + std::string(31, '[') + std::string(31, ']') + "}";
  const Reply r = s.call("POST", "/api/consent", token, ok);
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.json.value("error", "").find("x: unknown key"), std::string::npos) << r.text;
  EXPECT_EQ(s.store->participant("p00001")->progress.step, "consent") << "no refused call changed anything";
}

// Error messages quote a short, escaped prefix of what was sent, never all of it.
TEST(Transport, ErrorMessagesNeverEchoAnUnboundedValue) {
  TempDir dir;
  Server s(dir);
  const std::string token = enroll(s);
  const std::string huge(500000, 'x');
  const std::vector<std::pair<std::string, std::string>> calls{
      {"/api/consent", Json{{"accept", huge}}.dump()},
      {"/api/consent", Json{{"accept", Json::array({huge, huge})}}.dump()},
      {"/api/consent", Json{{huge, true}}.dump()},
      {"/api/missions/1/start", Json{{"preference_health", huge}, {"initial_trust", 0.5}}.dump()},
      {"/api/missions/" + std::string(10000, '9') + "/start", "{}"},
      {"/api/" + std::string(10000, 'z'), "{}"},
      {"/api/consent", "{\"accept\": tru" + huge},
  };
  for (const auto& [path, body] : calls) {
    const Reply r = s.call("POST", path, token, body);
    EXPECT_GE(r.status, 400) << path.substr(0, 40);
    EXPECT_LT(r.text.size(), 700u) << path.substr(0, 40) << ": " << r.text.substr(0, 200);
    EXPECT_EQ(r.text.find(std::string(100, 'x')), std::string::npos);
  }
  // Bytes that are not printable ASCII are shown escaped.
  const Reply r = s.call("POST", "/api/consent", token, "{\"accept\": \"\\u0007\xc3\xa9\"}");
  EXPECT_EQ(r.status, 400);
  EXPECT_NE(r.json.value("error", "").find("\\u0007"), std::string::npos) << r.text;
}

// Row 2: slowloris. More slow connections than any thread pool (the old one stopped at 2,048) are held while a
// new participant enrols: the enrolment is answered while every slow one is still open (none answered yet);
// each slow one is answered 408 and closed at the request deadline. No latency is asserted: the deadline
// (10 s) is only the guard of the property, the slow ones must outlast the enrolment.
TEST(Transport, SlowConnectionsNeverDelayANewParticipant) {
  const std::size_t fds = raise_fd_limit();
  const std::size_t attackers = std::min<std::size_t>(2500, fds > 600 ? (fds - 400) / 2 : 100);
  ASSERT_GE(attackers, 2100u) << "this test needs an open-file limit of at least 4600 (ulimit -n)";
  TempDir dir;
  Server s(dir, short_study(),
           {.threads = 8, .max_connections_per_client = 5000, .request_timeout = std::chrono::milliseconds(10'000)});
  std::vector<Raw> slow;
  slow.reserve(attackers);
  for (std::size_t i = 0; i < attackers; ++i) {
    slow.emplace_back(s.http->port(), "127.0.0.2");
    ASSERT_TRUE(slow.back().connected()) << i;
    slow.back().send("POST /api/studies/test-study/enroll HTTP/1.1\r\nHost: x\r\n");
  }
  for (auto& c : slow) c.send("X-Slow: 1\r\n");  // one more header line each, as a slowloris does
  const Reply r = s.post("/api/studies/test-study/enroll", "", {{"recruitment", {{"PROLIFIC_PID", "real"}}}});
  EXPECT_EQ(r.status, 200) << r.text;
  const auto held =
      static_cast<std::size_t>(std::count_if(slow.begin(), slow.end(), [](const Raw& c) { return !c.answered(); }));
  EXPECT_EQ(held, attackers) << "the new participant was answered only after " << attackers - held
                             << " slow connections had been closed";
  // At the deadline of the whole request each slow connection gets 408 and is closed (the waits are guards).
  std::size_t timed_out = 0;
  for (auto& c : slow) {
    const bool closed = c.read_for(std::chrono::milliseconds(timed_out == 0 ? 30'000 : 5000));
    if (closed && raw_status(c.received()) == 408) ++timed_out;
  }
  EXPECT_EQ(timed_out, attackers);
  EXPECT_TRUE(alive(s));
}

// Row 2 (cont.): a request that trickles, header by header or body byte by byte, ends at the deadline.
TEST(Transport, TricklingRequestsEndAtTheDeadlineWith408) {
  TempDir dir;
  Server s(dir, short_study(), {.threads = 8, .request_timeout = std::chrono::milliseconds(1200)});
  const std::string token = enroll(s);
  Raw headers(s.http->port()), body(s.http->port());
  headers.send("GET /api/health HTTP/1.1\r\n");
  body.send("POST /api/consent HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + token +
            "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n");
  const auto start = Clock::now();
  bool headers_closed = false, body_closed = false;
  for (int i = 0; i < 20 && !(headers_closed && body_closed); ++i) {
    if (!headers_closed) headers.send("X-Drip: " + std::to_string(i) + "\r\n");
    if (!body_closed) body.send("1\r\n \r\n");
    headers_closed = headers_closed || headers.read_for(std::chrono::milliseconds(150));
    body_closed = body_closed || body.read_for(std::chrono::milliseconds(150));
  }
  const double s_elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_TRUE(headers_closed && body_closed);
  EXPECT_LT(s_elapsed, 3.0);
  EXPECT_EQ(raw_status(headers.received()), 408) << headers.received().substr(0, 200);
  EXPECT_EQ(raw_status(body.received()), 408) << body.received().substr(0, 200);
  EXPECT_NE(body_of(body.received()).find("\"timeout\""), std::string::npos);
  EXPECT_EQ(s.store->participant("p00001")->progress.step, "consent");
}

// Row 3: the body limit holds whatever the framing; nothing of a refused body is stored.
TEST(Transport, BodiesOverTheLimitAre413WhateverTheFraming) {
  TempDir dir;
  Server s(dir);
  const std::string token = enroll(s);
  const std::string head = "POST /api/consent HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + token +
                           "\r\nContent-Type: application/json\r\n";
  // Valid JSON of 10 MiB, chunked: refused as soon as it passes 1 MiB.
  const std::string padded = "{\"accept\": true" + std::string(10u << 20, ' ') + "}";
  std::string chunked = head + "Transfer-Encoding: chunked\r\n\r\n";
  for (std::size_t at = 0; at < padded.size(); at += 0x10000) {
    const std::string part = padded.substr(at, 0x10000);
    std::ostringstream size;
    size << std::hex << part.size();
    chunked += size.str() + "\r\n" + part + "\r\n";
  }
  chunked += "0\r\n\r\n";
  Raw c(s.http->port());
  c.send(chunked);
  const std::string r = c.response();
  EXPECT_EQ(raw_status(r), 413) << r.substr(0, 300);
  EXPECT_NE(body_of(r).find("\"too_large\""), std::string::npos);
  // Content-Length over the limit: refused before the body is read.
  Raw d(s.http->port());
  d.send(head + "Content-Length: " + std::to_string(padded.size()) + "\r\n\r\n");
  EXPECT_EQ(raw_status(d.response()), 413);
  // No length at all: the body is empty (RFC 9112 §6.3), answered at once; the bytes after it are no request.
  Raw e(s.http->port());
  const auto before = Clock::now();
  e.send(head + "\r\n" + padded.substr(0, 1u << 16));
  const std::string er = e.response(std::chrono::milliseconds(3000));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - before).count(), 1.0);
  EXPECT_EQ(raw_status(er), 400) << er.substr(0, 300);
  EXPECT_NE(body_of(er).find("accept: required"), std::string::npos) << body_of(er);
  EXPECT_EQ(s.store->participant("p00001")->progress.step, "consent") << "a refused body was stored";
  EXPECT_TRUE(alive(s));
}

// Rows 4 and 14: headers are limited in all (request line included): 431, read no further.
TEST(Transport, OversizedHeadersAre431AndNotReadOn) {
  TempDir dir;
  Server s(dir);
  {  // 100,000 header lines of 8 KB: the server answers 431 long before, and closes.
    Raw c(s.http->port());
    c.send("GET /api/health HTTP/1.1\r\nHost: x\r\n");
    const std::string line = "X-Big: " + std::string(8000, 'h') + "\r\n";
    std::size_t sent = 0;
    while (sent < 100000 && c.send(line)) ++sent;
    EXPECT_LT(sent, 3000u) << "the server kept reading headers";  // 24 MB: what the socket buffers can take
    EXPECT_EQ(raw_status(c.response()), 431) << c.received().substr(0, 200);
  }
  {  // one 100 KB header line
    Raw c(s.http->port());
    c.send("GET /api/health HTTP/1.1\r\nHost: x\r\nX-Long: " + std::string(100000, 'a') + "\r\n\r\n");
    const std::string r = c.response();
    EXPECT_EQ(raw_status(r), 431);
    EXPECT_NE(body_of(r).find("\"too_large\""), std::string::npos);
  }
  {  // a request line that never ends
    Raw c(s.http->port());
    c.send("GET /" + std::string(200000, 'a'));
    EXPECT_EQ(raw_status(c.response()), 431);
  }
  EXPECT_TRUE(alive(s));
}

// Row 5: idle keep-alive connections cost no CPU (the old transport polled each one: 188 % of a core for 1,000).
TEST(Transport, ThousandIdleConnectionsCostUnderFivePercentOfACore) {
  raise_fd_limit();
  TempDir dir;
  Server s(dir);
  std::vector<Raw> idle;
  for (int i = 0; i < 1000; ++i) {
    idle.emplace_back(s.http->port(), "127.0.0." + std::to_string(2 + i % 8));
    ASSERT_TRUE(idle.back().connected());
    // half of them after one request (keep-alive), half before any
    if (i % 2 == 0) {
      idle.back().send("GET /api/health HTTP/1.1\r\nHost: x\r\n\r\n");
      ASSERT_EQ(raw_status(idle.back().response()), 200);
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double cpu0 = cpu_seconds();
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const double share = (cpu_seconds() - cpu0) / std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_LT(share, 0.05) << "1,000 idle connections cost " << 100 * share << " % of a core";
  EXPECT_TRUE(eventually([&] { return s.http->connections() == 1000; })) << s.http->connections();
}

// Idle connections are closed after the keep-alive timeout.
TEST(Transport, IdleConnectionsAreClosedAfterTheIdleTimeout) {
  TempDir dir;
  Server s(dir, short_study(), {.threads = 8, .idle_timeout = std::chrono::milliseconds(500)});
  Raw fresh(s.http->port()), used(s.http->port());
  used.send("GET /api/health HTTP/1.1\r\nHost: x\r\n\r\n");
  ASSERT_EQ(raw_status(used.response()), 200);
  EXPECT_TRUE(fresh.read_for(std::chrono::milliseconds(3000)));
  EXPECT_TRUE(used.read_for(std::chrono::milliseconds(3000)));
  // The server's side of a closed connection is released once its last handler has returned.
  EXPECT_TRUE(eventually([&] { return s.http->connections() == 0; })) << s.http->connections();
}

// Connections in all and per client address: the ones beyond are refused at once (503), never queued; other
// clients are served meanwhile.
TEST(Transport, ConnectionsBeyondThePerClientCapAreRefusedAtOnce) {
  TempDir dir;
  Server s(dir, short_study(), {.threads = 8, .max_connections = 20, .max_connections_per_client = 5});
  std::vector<Raw> held;
  for (int i = 0; i < 5; ++i) held.emplace_back(s.http->port(), "127.0.0.3");
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  Raw sixth(s.http->port(), "127.0.0.3");
  const auto before = Clock::now();
  const std::string r = sixth.response(std::chrono::milliseconds(2000));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - before).count(), 0.5);
  EXPECT_EQ(raw_status(r), 503) << r.substr(0, 200);
  EXPECT_NE(body_of(r).find("too many open connections"), std::string::npos);
  EXPECT_TRUE(alive(s)) << "another client is served";
  // In all: 5 + 5 + 5 + 5 = 20 fill the server. Idle ones make room for a new client (issue 22: the longest
  // waiting of the address holding the most is closed) ...
  for (int i = 0; i < 15; ++i) held.emplace_back(s.http->port(), "127.0.0." + std::to_string(4 + i / 5));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  {
    Raw fresh(s.http->port(), "127.0.0.9");
    fresh.send("GET /api/health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(raw_status(fresh.response()), 200);
    EXPECT_LE(s.http->connections(), 20u);
  }
  held.clear();
  s.client.reset();  // its keep-alive connection is idle too
  // ... connections answering a request (admin event streams) do not: then the next is refused too.
  ASSERT_TRUE(eventually([&] { return s.http->connections() == 0; }));
  std::vector<Raw> streams;
  for (int i = 0; i < 20; ++i) {
    streams.emplace_back(s.http->port(), "127.0.0." + std::to_string(10 + i / 5));
    streams.back().send("GET /api/admin/events HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + kAdmin + "\r\n\r\n");
    EXPECT_EQ(raw_status(streams.back().response(std::chrono::milliseconds(2000))), 200);
  }
  Raw over(s.http->port(), "127.0.0.20");
  EXPECT_EQ(raw_status(over.response(std::chrono::milliseconds(2000))), 503);
  streams.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(raw_status(raw_http(s.http->port(), "GET /api/health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")),
            200)
      << "the slots are free again";
}

// Row 13: framing per RFC 9112: one Content-Length of digits, or chunked alone.
TEST(Transport, AmbiguousFramingIs400) {
  TempDir dir;
  Server s(dir);
  const std::string token = enroll(s);
  const std::string head = "POST /api/consent HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + token +
                           "\r\nContent-Type: application/json\r\n";
  const std::string body = "{\"accept\":true}";  // 15 bytes
  const std::vector<std::string> framings{
      "Content-Length: 15\r\nContent-Length: 16\r\n",
      "Content-Length: 15\r\nContent-Length: 15\r\n",
      "Content-Length: 0xf\r\n",
      "Content-Length: 15, 15\r\n",
      "Content-Length: +15\r\n",
      "Content-Length: 15\r\nTransfer-Encoding: chunked\r\n",
      "Transfer-Encoding: gzip\r\n",
      "Transfer-Encoding: chunked\r\nTransfer-Encoding: chunked\r\n",
  };
  for (const auto& f : framings) {
    Raw c(s.http->port());
    c.send(head + f + "\r\n" + body);
    EXPECT_EQ(raw_status(c.response()), 400) << f;
  }
  EXPECT_EQ(s.store->participant("p00001")->progress.step, "consent");
  Raw ok(s.http->port());
  ok.send(head + "Content-Length: 15\r\n\r\n" + body);
  EXPECT_EQ(raw_status(ok.response()), 200) << ok.received();
}

// Rows 11 and 12: strict bodies and paths.
TEST(Transport, StrictBodiesPathsAndAdminWrites) {
  TempDir dir;
  Server s(dir);
  const std::string token = enroll(s);
  const int port = s.http->port();
  const auto send = [&](const std::string& request) {
    Raw c(port);
    c.send(request);
    return c.response();
  };
  const std::string auth = "Authorization: Bearer " + token + "\r\n";
  const auto without_type = [&](const std::string& type) {
    return "POST /api/consent HTTP/1.1\r\nHost: x\r\n" + auth + type + "Content-Length: 15\r\n\r\n{\"accept\":true}";
  };
  EXPECT_EQ(raw_status(send(without_type(""))), 415);
  EXPECT_EQ(raw_status(send(without_type("Content-Type: text/plain\r\n"))), 415);
  EXPECT_EQ(raw_status(send(without_type("Content-Type: application/x-www-form-urlencoded\r\n"))), 415);
  const std::vector<std::string> bad_bodies{"{\"accept\": true, \"accept\": false}",
                                            std::string("{\"accept\": true}\0", 17), "{\"accept\": true} x",
                                            "{\"accept\": true}{}"};
  for (const auto& b : bad_bodies) {
    const std::string r = send(post("/api/consent", b, auth));
    EXPECT_EQ(raw_status(r), 400) << b;
  }
  EXPECT_NE(body_of(send(post("/api/consent", bad_bodies[0], auth))).find("'accept' is given twice"),
            std::string::npos);
  EXPECT_EQ(s.store->participant("p00001")->progress.step, "consent") << "no refused body was stored";
  EXPECT_EQ(raw_status(send(post("/api/consent", "{\"accept\": true}", auth + "X-Ok: 1\r\n"))), 200);
  pass_intro(s, token);  // consent repeated, then demographics and instructions
  for (const auto& m : {"01", "+1", "1.0", "0x1", "%31"}) {
    const Reply r = s.post(std::string("/api/missions/") + m + "/start", token,
                           {{"preference_health", 0.5}, {"initial_trust", 0.5}});
    if (std::string(m) == "%31")
      EXPECT_EQ(r.status, 200) << "%31 is '1' once decoded";
    else
      EXPECT_EQ(r.status, 400) << m << ": " << r.text;
  }
  // Admin writes: only with the Authorization header (the ?token= of links and streams is for GETs).
  const std::string exclude = "/api/admin/participants/p00001/exclude";
  EXPECT_EQ(raw_status(send(post(exclude + "?token=" + kAdmin, "{\"excluded\": true}"))), 401);
  EXPECT_FALSE(s.store->participant("p00001")->excluded);
  EXPECT_EQ(raw_status(send(post(exclude, "{\"excluded\": true}", "Authorization: Bearer " + kAdmin + "\r\n"))), 200);
  EXPECT_TRUE(s.store->participant("p00001")->excluded);
}

// Row 14: /static/ serves the page folders only, not the web folder's README or build tools.
TEST(Transport, StaticServesOnlyThePageFolders) {
  TempDir dir;
  fs::create_directories(dir.path / "web" / "tools");
  fs::create_directories(dir.path / "web" / "vendor");
  std::ofstream(dir.path / "web" / "README.md") << "notes";
  std::ofstream(dir.path / "web" / "tools" / "copy-vendor.mjs") << "build";
  std::ofstream(dir.path / "web" / "vendor" / "lib.js") << "lib";
  std::ofstream(dir.path / "web" / "participant" / "notes.md") << "notes";
  std::ofstream(dir.path / "web" / "participant" / ".env") << "secret";
  Server s(dir);
  EXPECT_EQ(s.get("/static/participant/app.js").status, 200);
  EXPECT_EQ(s.get("/static/vendor/lib.js").text, "lib");
  for (const auto& p :
       {"/static/README.md", "/static/tools/copy-vendor.mjs", "/static/participant/notes.md",
        "/static/participant/.env", "/static/participant/../README.md", "/static/vendor/../tools/copy-vendor.mjs"}) {
    EXPECT_EQ(s.get(p).status, 404) << p;
  }
}

// The admin event stream is event-driven too: a new event reaches it at once, and it ends at shutdown.
TEST(Transport, EventStreamDeliversAtOnceAndEndsAtShutdown) {
  TempDir dir;
  auto s = std::make_unique<Server>(dir);
  Raw stream(s->http->port());
  stream.send("GET /api/admin/events HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + kAdmin + "\r\n\r\n");
  stream.read_for(std::chrono::milliseconds(300));
  ASSERT_NE(stream.received().find("text/event-stream"), std::string::npos) << stream.received();
  ASSERT_NE(stream.received().find("connected to test-study"), std::string::npos);
  const auto before = Clock::now();
  enroll(*s);
  while (stream.received().find("event: participant") == std::string::npos &&
         Clock::now() - before < std::chrono::seconds(3)) {
    stream.read_for(std::chrono::milliseconds(20));
  }
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - before).count(), 0.5);
  EXPECT_NE(stream.received().find("\"id\":\"p00001\""), std::string::npos);
  s.reset();  // shutdown: the stream is ended, not left hanging
  EXPECT_TRUE(stream.read_for(std::chrono::milliseconds(3000)));
}

namespace {

std::vector<Json> log_lines(const fs::path& file) {
  std::vector<Json> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) out.push_back(Json::parse(line));
  return out;
}

// A self-signed certificate for 127.0.0.1 and its key (and a second key that is not its), made with openssl.
struct Certificate {
  fs::path cert, key, other_key;
  explicit Certificate(const fs::path& dir)
      : cert(dir / "cert.pem"), key(dir / "key.pem"), other_key(dir / "other.pem") {
    const std::string make =
        "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 "
        "-addext subjectAltName=IP:127.0.0.1 -keyout " +
        key.string() + " -out " + cert.string() + " >/dev/null 2>&1 && openssl genrsa -out " + other_key.string() +
        " 2048 >/dev/null 2>&1";
    EXPECT_EQ(std::system(make.c_str()), 0) << make;
  }
};

}  // namespace

// HTTPS in tava serve itself: the API over TLS with HSTS, plain HTTP refused on that port, and a clear error for
// a key that is not the certificate's, a missing file or a half configuration.
TEST(Transport, ServesHttpsWithHstsAndRefusesABadKey) {
  TempDir dir;
  const Certificate c(dir.path);
  Server s(dir, short_study(), {.threads = 8, .tls_cert = c.cert.string(), .tls_key = c.key.string()});
  httplib::SSLClient https("127.0.0.1", s.http->port());
  https.set_ca_cert_path(c.cert.string());
  https.enable_server_certificate_verification(true);
  const auto health = https.Get("/api/health");
  ASSERT_TRUE(health) << httplib::to_string(health.error());
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(health->get_header_value("Strict-Transport-Security"), "max-age=31536000");
  const auto enrolled = https.Post("/api/studies/test-study/enroll", "{}", "application/json");
  ASSERT_TRUE(enrolled);
  EXPECT_EQ(enrolled->status, 200) << enrolled->body;
  Raw plain(s.http->port());  // a plain HTTP request on the TLS port gets no HTTP answer
  plain.send("GET /api/health HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(raw_status(plain.response(std::chrono::milliseconds(2000))), 0);

  auto store = tava::store::open_store(TempDir().db());
  tava::server::ServiceOptions options;
  options.admin_token = kAdmin;
  tava::server::Studies service(*store, options);
  service.add(short_study());
  const auto construct = [&](const std::string& cert, const std::string& key) -> std::string {
    try {
      tava::server::HttpServer bad(service, {.port = 0, .tls_cert = cert, .tls_key = key});
    } catch (const tava::InvalidInput& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(construct(c.cert.string(), c.other_key.string()).find("is not the key of the certificate"),
            std::string::npos);
  EXPECT_NE(construct(c.cert.string(), (dir.path / "missing.pem").string()).find("--tls-key: cannot read"),
            std::string::npos);
  EXPECT_NE(construct(c.key.string(), c.key.string()).find("--tls-cert: "), std::string::npos);
  EXPECT_NE(construct(c.cert.string(), "").find("give both"), std::string::npos);
}

// Behind a reverse proxy: X-Forwarded-For names the client only when the peer is a trusted proxy;
// the recorded address (access log) is then the forwarded one, else the peer's; spoofed hops before the
// nearest untrusted one are ignored; a trusted proxy's connections are not held to the per-client cap.
TEST(Transport, ForwardedClientAddressesAreBelievedOnlyFromTrustedProxies) {
  TempDir dir;
  const fs::path log = dir.path / "access.log";
  {
    Server s(
        dir, short_study(),
        {.threads = 8, .max_connections_per_client = 2, .trusted_proxies = {"127.0.0.1"}, .access_log = log.string()});
    const auto get = [&](const std::string& source, const std::string& headers) {
      Raw c(s.http->port(), source);
      c.send("GET /api/health?token=secret HTTP/1.1\r\nHost: x\r\n" + headers + "\r\n");
      return raw_status(c.response());
    };
    EXPECT_EQ(get("127.0.0.1", "X-Forwarded-For: 203.0.113.7\r\n"), 200);
    EXPECT_EQ(get("127.0.0.2", "X-Forwarded-For: 203.0.113.7\r\n"), 200);              // not a trusted proxy
    EXPECT_EQ(get("127.0.0.1", "X-Forwarded-For: 6.6.6.6, 198.51.100.2\r\n"), 200);    // the client forged the first
    EXPECT_EQ(get("127.0.0.1", "X-Forwarded-For: 198.51.100.3, 127.0.0.1\r\n"), 200);  // two trusted hops
    EXPECT_EQ(get("127.0.0.1", "Forwarded: for=\"[2001:db8::1]:4711\";proto=https\r\n"), 200);
    EXPECT_EQ(get("127.0.0.1", "Forwarded: for=192.0.2.60:443, for=192.0.2.61\r\n"), 200);
    EXPECT_EQ(get("127.0.0.1", "X-Forwarded-For: not-an-address\r\n"), 200);
    EXPECT_EQ(get("127.0.0.1", ""), 200);
    // Three connections at once from the proxy (cap 2 per client): all served.
    std::vector<Raw> held;
    for (int i = 0; i < 3; ++i) held.emplace_back(s.http->port(), "127.0.0.1");
    for (auto& h : held) h.send("GET /api/health HTTP/1.1\r\nHost: x\r\nX-Forwarded-For: 192.0.2.9\r\n\r\n");
    for (auto& h : held) EXPECT_EQ(raw_status(h.response()), 200);
  }
  const auto lines = log_lines(log);
  ASSERT_EQ(lines.size(), 11u);
  // Forwarded is not the header believed by default (--proxy-header x-forwarded-for): the proxy's own address.
  const std::vector<std::string> expected{"203.0.113.7", "127.0.0.2", "198.51.100.2", "198.51.100.3",
                                          "127.0.0.1",   "127.0.0.1", "127.0.0.1",    "127.0.0.1"};
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(lines[i]["client"], expected[i]) << i;
  EXPECT_EQ(lines[0]["path"], "/api/health") << "the query (it may hold the admin token) is never logged";
  EXPECT_EQ(lines[0]["status"], 200);
  EXPECT_EQ(lines[0]["method"], "GET");
}

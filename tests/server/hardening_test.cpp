// The second round of attacks on the server (issue 22), each with its real bytes over loopback, and what the
// server does: the status it answers, what it stores or records, what it costs in memory, and that a real
// participant still gets through. "Another client" is another loopback source address (127.0.0.2, …).
#include <gtest/gtest.h>
#include <openssl/ssl.h>
#include <poll.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "harness.hpp"
#include "raw_connection.hpp"
#include "tava/server/connection_limits.hpp"
#include "tava/server/protect.hpp"
#include "tava/stats/csv.hpp"

using namespace harness;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

using Conn = tava::test::RawConnection;  // tests/support/raw_connection.hpp

// Resident memory of this process (the server runs in it), in MB.
double rss_mb() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / 1e6;
}

std::string header_of(const std::string& raw, const std::string& name) {
  std::string lower = raw.substr(0, raw.find("\r\n\r\n"));
  for (auto& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  std::string key = "\r\n" + name + ":";
  for (auto& ch : key) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const auto at = lower.find(key);
  if (at == std::string::npos) return "";
  const auto begin = raw.find_first_not_of(' ', at + key.size());
  return raw.substr(begin, raw.find("\r\n", begin) - begin);
}

std::string enroll_request(const std::string& extra = "") {
  return "POST /api/studies/test-study/enroll HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n" + extra +
         "Content-Length: 2\r\nConnection: close\r\n\r\n{}";
}

std::vector<Json> log_lines(const fs::path& file) {
  std::vector<Json> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) out.push_back(Json::parse(line));
  return out;
}

}  // namespace

// Point 1: from a trusted proxy exactly one header names the client (default X-Forwarded-For, what the shipped
// nginx.conf sets); a forged Forwarded changes no recorded address and no rate limit. With --proxy-header
// forwarded it is the other way round.
TEST(Hardening, OnlyTheConfiguredProxyHeaderIsBelieved) {
  TempDir dir;
  const fs::path log = dir.path / "access.log";
  {
    Server s(dir, short_study(),
             [](tava::server::ServiceOptions& o) {
               o.enroll_per_minute = 1;
               o.enroll_burst = 2;
             },
             {.threads = 4, .trusted_proxies = {"127.0.0.1"}, .access_log = log.string()});
    std::string codes;
    for (int i = 1; i <= 4; ++i) {
      const std::string forged = "Forwarded: for=10.0.1." + std::to_string(i) + "\r\n";
      codes += std::to_string(raw_status(raw_http(s.http->port(), enroll_request(forged)))) + " ";
    }
    EXPECT_EQ(codes, "200 200 429 429 ") << "each forged Forwarded would have been a new client";
    // The X-Forwarded-For the proxy appends names the participant: another client, enrolled.
    EXPECT_EQ(raw_status(raw_http(s.http->port(), enroll_request("X-Forwarded-For: 203.0.113.9\r\n"))), 200);
  }
  const auto lines = log_lines(log);
  ASSERT_EQ(lines.size(), 5u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(lines[i]["client"], "127.0.0.1") << i;
  EXPECT_EQ(lines[4]["client"], "203.0.113.9");

  TempDir dir2;
  const fs::path log2 = dir2.path / "access.log";
  {
    Server s(
        dir2, short_study(), {},
        {.threads = 4, .trusted_proxies = {"127.0.0.1"}, .proxy_header = "forwarded", .access_log = log2.string()});
    EXPECT_EQ(raw_status(raw_http(s.http->port(), enroll_request("X-Forwarded-For: 10.9.9.9\r\n"))), 200);
    EXPECT_EQ(raw_status(raw_http(s.http->port(), enroll_request("Forwarded: for=\"[2001:db8::7]:443\"\r\n"))), 200);
  }
  const auto lines2 = log_lines(log2);
  ASSERT_EQ(lines2.size(), 2u);
  EXPECT_EQ(lines2[0]["client"], "127.0.0.1") << "X-Forwarded-For is ignored with --proxy-header forwarded";
  EXPECT_EQ(lines2[1]["client"], "2001:db8::7");

  auto store = tava::store::open_store(TempDir().db());
  tava::server::ServiceOptions options;
  options.admin_token = kAdmin;
  tava::server::Studies service(*store, options);
  service.add(short_study());
  try {
    tava::server::HttpServer bad(service, {.port = 0, .proxy_header = "x-real-ip"});
    ADD_FAILURE() << "an unknown proxy header was accepted";
  } catch (const tava::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("--proxy-header: 'x-real-ip'"), std::string::npos) << e.what();
  }
}

// Point 2, the rule: above 80 % of the total cap a new connection evicts one that is idle or has not completed
// a request, from the client holding the most, the one waiting longest; busy ones never; caps per /64 and /24.
TEST(Hardening, ConnectionLimitsEvictTheLongestIdleOfTheBiggestHolder) {
  using tava::server::ConnectionLimits;
  EXPECT_EQ(ConnectionLimits::network("2001:db8:1:2:3:4:5:6"), "2001:db8:1:2::/64");
  EXPECT_EQ(ConnectionLimits::network("192.0.2.77"), "192.0.2.0/24");
  EXPECT_EQ(ConnectionLimits::network("not an address"), "");

  // 10 in all, 6 per address, 3 per /64; from 8 on (80 %) each new connection evicts one.
  ConnectionLimits limits({.total = 10, .per_client = 6, .per_64 = 3, .per_24 = 0});
  std::vector<std::string> evicted;
  const auto open = [&](const std::string& client, const std::string& name) {
    std::this_thread::sleep_for(1ms);  // each waits a little longer than the next
    const auto id = limits.acquire(client, false);
    if (id != 0) limits.attach(id, [&evicted, name] { evicted.push_back(name); });
    return id;
  };
  const auto a1 = open("10.0.0.1", "a1");
  for (int i = 2; i <= 6; ++i) EXPECT_NE(open("10.0.0.1", "a" + std::to_string(i)), 0u);
  EXPECT_EQ(open("10.0.0.1", "a7"), 0u) << "per-client cap";
  EXPECT_NE(open("10.0.0.2", "b1"), 0u);
  EXPECT_NE(open("10.0.0.2", "b2"), 0u);
  EXPECT_EQ(limits.total(), 8u);
  EXPECT_TRUE(evicted.empty()) << "below the pressure mark";
  limits.busy(a1);
  for (const char* v6 : {"2001:db8::1", "2001:db8::2", "2001:db8::3"}) EXPECT_NE(open(v6, v6), 0u);
  EXPECT_EQ(evicted, (std::vector<std::string>{"a2", "a3", "a4"}))
      << "the longest waiting of the address holding the most; a1 answers a request";
  EXPECT_EQ(open("2001:db8::4", "v6"), 0u) << "a fourth address of the same /64";
  EXPECT_EQ(evicted.size(), 3u) << "a refused connection evicts nothing";
  limits.idle(a1);  // a1 waits for its next request from now on: the newest of 10.0.0.1
  EXPECT_NE(open("2001:db8:0:1::1", "other64"), 0u) << "another /64";
  EXPECT_EQ(evicted.back(), "a5");
  EXPECT_EQ(limits.total(), 8u);
  EXPECT_EQ(limits.evicted(), 4u);
}

// Point 2 over loopback: 4 clients fill a cap of 100 with idle connections (25 each, under the per-client cap of
// 30), at the whole cap; a new participant still enrols at once, and the server holds at most the cap.
TEST(Hardening, IdleConnectionsCannotFillTheServer) {
  TempDir dir;
  Server s(dir, short_study(), {.threads = 4, .max_connections = 100, .max_connections_per_client = 30});
  const double before = rss_mb();
  std::vector<Conn> idle;
  for (int round = 0; round < 2; ++round) {  // the attacker reconnects: twice the cap in all
    for (int c = 2; c <= 5; ++c) {
      for (int i = 0; i < 25; ++i) idle.emplace_back(s.http->port(), "127.0.0." + std::to_string(c));
    }
  }
  std::this_thread::sleep_for(200ms);
  EXPECT_LE(s.http->connections(), 100u);
  const auto t0 = Clock::now();
  const std::string r = raw_http(s.http->port(), enroll_request(), "127.0.0.9");
  EXPECT_EQ(raw_status(r), 200) << r;
  EXPECT_LT(Clock::now() - t0, 2s);
  EXPECT_LE(s.http->connections(), 100u);
  EXPECT_LT(rss_mb() - before, 30.0) << "200 connections";
  // A /24 cap: a client's neighbours share it.
  TempDir dir2;
  Server capped(dir2, short_study(), {.threads = 4, .max_connections_per_24 = 3});
  std::vector<Conn> held;
  for (int c = 2; c <= 4; ++c) held.emplace_back(capped.http->port(), "127.0.0." + std::to_string(c));
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(raw_status(raw_http(capped.http->port(), enroll_request(), "127.0.0.5")), 503);
}

// Point 2: a TLS handshake that is never finished is dropped after --tls-handshake-timeout, and it holds a slot
// meanwhile (it counts towards the caps).
TEST(Hardening, TlsHandshakesThatDoNotFinishAreDropped) {
  TempDir dir;
  const fs::path cert = dir.path / "cert.pem", key = dir.path / "key.pem";
  const std::string make = "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 -keyout " +
                           key.string() + " -out " + cert.string() + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(make.c_str()), 0);
  Server s(dir, short_study(),
           {.threads = 4, .tls_handshake_timeout = 300ms, .tls_cert = cert.string(), .tls_key = key.string()});
  Conn silent(s.http->port());
  ASSERT_TRUE(silent.connected());
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(s.http->connections(), 1u);
  EXPECT_TRUE(silent.read_until_closed(5000ms)) << "the half-open handshake is closed";
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(s.http->connections(), 0u);

  // Point 8: TLS 1.2 offers forward-secret AEAD suites only.
  const auto handshake = [&](const char* ciphers) {
    SSL_CTX* ctx = SSL_CTX_new(TLS_client_method());
    SSL_CTX_set_max_proto_version(ctx, TLS1_2_VERSION);
    SSL_CTX_set_cipher_list(ctx, ciphers);
    Conn c(s.http->port());
    SSL* ssl = SSL_new(ctx);
    SSL_set_fd(ssl, c.fd());
    const bool ok = SSL_connect(ssl) == 1;
    SSL_free(ssl);
    SSL_CTX_free(ctx);
    return ok;
  };
  EXPECT_TRUE(handshake("ECDHE-RSA-AES128-GCM-SHA256"));
  EXPECT_TRUE(handshake("ECDHE-RSA-CHACHA20-POLY1305"));
  EXPECT_FALSE(handshake("AES128-SHA:AES256-SHA:AES128-GCM-SHA256")) << "static RSA";
  EXPECT_FALSE(handshake("ECDHE-RSA-AES128-SHA:ECDHE-RSA-AES256-SHA384")) << "CBC";
}

// Point 3: a chunk line (size and extensions) or trailers beyond the limits are refused, never buffered; HTTP/1.0
// with chunked and HTTP/1.1 without Host are 400.
TEST(Hardening, ChunkLinesAndTrailersAreBounded) {
  TempDir dir;
  Server s(dir, short_study(), {.threads = 4});
  const int port = s.http->port();
  const std::string token = enroll_token(s);
  const std::string head = "POST /api/consent HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + token +
                           "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n";
  const double before = rss_mb();
  const auto flood = [&](const std::string& start) {
    Conn c(port);
    c.send(head + start);
    const std::string block(64 * 1024, 'a');
    for (int i = 0; i < 256 && !c.readable(); ++i) {  // up to 16 MiB, until the server answers
      if (!c.send(block)) break;
    }
    return raw_status(c.response());
  };
  EXPECT_EQ(flood("2d;a="), 400) << "chunk extension";
  EXPECT_EQ(flood("f"), 400) << "chunk size digits";
  EXPECT_EQ(flood("0\r\nX-Trailer: "), 400) << "trailer";
  EXPECT_LT(rss_mb() - before, 20.0) << "the bytes were not kept";

  const auto status = [&](const std::string& request) { return raw_status(raw_http(port, request)); };
  EXPECT_EQ(status("POST /api/consent HTTP/1.0\r\nHost: x\r\nAuthorization: Bearer " + token +
                   "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"
                   "f\r\n{\"accept\":true}\r\n0\r\n\r\n"),
            400);
  EXPECT_EQ(status("GET /api/health HTTP/1.1\r\nConnection: close\r\n\r\n"), 400) << "no Host";
  EXPECT_EQ(status("GET /api/health HTTP/1.1\r\nHost: a\r\nHost: b\r\nConnection: close\r\n\r\n"), 400);
  EXPECT_EQ(status("GET /api/health HTTP/1.0\r\n\r\n"), 200) << "HTTP/1.0 needs no Host";
  // Small extensions and trailers are still fine: the participant consents.
  EXPECT_EQ(status(head.substr(0, head.size() - 2) + "Connection: close\r\n\r\nf;ext=1\r\n{\"accept\":true}\r\n0\r\n"
                                                     "X-Trailer: 1\r\n\r\n"),
            200);
}

// Point 4: text cells a spreadsheet would run as formulas get a leading ' in every CSV; numbers never; tava's
// reader takes it off again.
TEST(Hardening, CsvCellsNeverStartAFormula) {
  using tava::stats::csv_field;
  EXPECT_EQ(csv_field("=1+1"), "'=1+1");
  EXPECT_EQ(csv_field("=HYPERLINK(\"http://evil.example/?leak=\"&A1,\"Click\")"),
            "\"'=HYPERLINK(\"\"http://evil.example/?leak=\"\"&A1,\"\"Click\"\")\"");
  EXPECT_EQ(csv_field("+31 6 1234"), "'+31 6 1234");
  EXPECT_EQ(csv_field("-x"), "'-x");
  EXPECT_EQ(csv_field("@SUM(A1)"), "'@SUM(A1)");
  EXPECT_EQ(csv_field("\tx"), "'\tx");
  EXPECT_EQ(csv_field("\rx"), "\"'\rx\"");
  EXPECT_EQ(csv_field("'quoted"), "''quoted") << "so that one ' always comes off";
  EXPECT_EQ(csv_field("-0.25"), "-0.25");
  EXPECT_EQ(csv_field("+3"), "+3");
  EXPECT_EQ(csv_field("1e-3"), "1e-3");
  EXPECT_EQ(csv_field("Dutch"), "Dutch");
  for (const std::string text : {"=1+1", "'quoted", "''", "-x", "-0.25", "\tx", "plain", "@a,b"}) {
    const auto table = tava::stats::parse_csv("h\n" + csv_field(text) + "\n", "t");
    EXPECT_EQ(table.at(0, 0), text);
  }

  TempDir dir;
  Server s(dir);
  const std::string token = enroll_token(s);
  ASSERT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
  Json d = demographics();
  const std::string evil = "=HYPERLINK(\"http://evil.example/?leak=\"&A1,\"Click\")";
  d["demographics"]["nationality"] = evil;
  ASSERT_EQ(s.post("/api/demographics", token, d).status, 200);
  for (const std::string file : {"participants.csv", "questionnaires.csv"}) {
    const std::string csv = s.csv(file);
    EXPECT_NE(csv.find("\"'=HYPERLINK("), std::string::npos) << file << "\n" << csv;
    EXPECT_EQ(csv.find(",=HYPERLINK"), std::string::npos) << file;
    EXPECT_EQ(csv.find(",\"=HYPERLINK"), std::string::npos) << file;
  }
  EXPECT_NE(s.csv("questionnaires.csv").find(",23,"), std::string::npos) << "numbers as they are";
}

// Point 5: comprehension answers are the question's options (400 otherwise), stored attempts are capped, and a
// participant's stored event details are bounded in bytes; the participant still goes on.
TEST(Hardening, StoredTextIsBounded) {
  TempDir dir;
  Server s(dir);
  const std::string token = enroll_token(s);
  ASSERT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
  ASSERT_EQ(s.post("/api/demographics", token, demographics()).status, 200);
  const auto& questions = short_study().testbed.comprehension;
  ASSERT_FALSE(questions.empty());
  Json junk = comprehension_answers();
  junk[questions[0].id] = std::string(1000, 'x');
  const Reply refused = s.post("/api/instructions", token, {{"comprehension", junk}});
  EXPECT_EQ(refused.status, 400);
  EXPECT_NE(refused.json.value("error", "").find("is not one of the question's"), std::string::npos) << refused.text;
  Json wrong = comprehension_answers();
  for (const auto& o : questions[0].options) {
    if (o != questions[0].answer) wrong[questions[0].id] = o;
  }
  for (int i = 0; i < 30; ++i) {
    const Reply r = s.post("/api/instructions", token, {{"comprehension", wrong}});
    ASSERT_EQ(r.status, 200) << r.text;
    EXPECT_FALSE(r.json.value("correct", true));
  }
  const auto participant = s.service->participants().state(token).participant;
  int attempts = 0;
  for (const auto& e : s.store->events(participant)) attempts += e.detail.find("\"instructions\"") != std::string::npos;
  EXPECT_EQ(attempts, 20) << "30 wrong attempts, 20 stored";
  EXPECT_EQ(s.post("/api/instructions", token, {{"comprehension", comprehension_answers()}}).status, 200);

  // The page's events with their longest details, 50 a request, until the server stops storing them: at the
  // byte bound (256 KiB), before the count bound (5000 events).
  Json batch = Json::array();
  for (int i = 0; i < 50; ++i)
    batch.push_back({{"event", "page"}, {"client_ms", i}, {"detail", {{"screen", std::string(64, 's')}}}});
  int stored = 0, status = 0;
  for (int i = 0; i < 100 && (status = s.post("/api/events", token, {{"events", batch}}).status) == 200; ++i) ++stored;
  EXPECT_EQ(status, 413);
  std::size_t bytes = 0;
  const auto events = s.store->events(participant);
  for (const auto& e : events) bytes += e.detail.size();
  EXPECT_LE(bytes, 256u * 1024u);
  EXPECT_GT(bytes, 250u * 1024u);
  EXPECT_LT(events.size(), 5000u);
  EXPECT_EQ(s.get("/api/state", token).status, 200) << "the participant goes on";
}

// Point 6: wrong admin credentials from one address are limited (429 with Retry-After, growing back-off,
// logged); the right token from another address still works; admin tokens have at least 128 bits.
TEST(Hardening, WrongAdminTokensAreLimitedPerAddress) {
  tava::server::AdminGuard guard(3, std::chrono::seconds(10));
  std::vector<std::string> logged;
  guard.log = [&](const std::string& line) { logged.push_back(line); };
  const auto t = Clock::now();
  std::vector<int> locks;
  for (int i = 0; i < 8; ++i) locks.push_back(guard.failed("192.0.2.1", t));
  EXPECT_EQ(locks, (std::vector<int>{0, 0, 0, 1, 2, 4, 8, 10}));
  EXPECT_EQ(guard.locked_for("192.0.2.1", t + std::chrono::seconds(3)), 7);
  EXPECT_EQ(guard.locked_for("192.0.2.2", t), 0);
  EXPECT_EQ(guard.failed("2001:db8::1", t) + guard.failed("2001:db8::2", t), 0);
  EXPECT_EQ(guard.failed("2001:db8::3", t) + guard.failed("2001:db8::4", t), 1) << "one /64: one record";
  ASSERT_EQ(logged.size(), 6u);
  EXPECT_EQ(logged[0], "admin credentials: 4 wrong in a row from 192.0.2.1; locked out for 1 s");
  guard.succeeded("192.0.2.1");
  EXPECT_EQ(guard.locked_for("192.0.2.1", t), 0);

  TempDir dir;
  Server s(dir);
  const auto admin_get = [&](const std::string& from, const std::string& token) {
    return raw_http(s.http->port(),
                    "GET /api/admin/participants HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + token +
                        "\r\nConnection: close\r\n\r\n",
                    from);
  };
  std::string codes;
  for (int i = 0; i < 7; ++i)
    codes += std::to_string(raw_status(admin_get("127.0.0.2", "guess-" + std::to_string(i)))) + " ";
  EXPECT_EQ(codes, "401 401 401 401 401 401 429 ");
  const std::string locked = admin_get("127.0.0.2", kAdmin);
  EXPECT_EQ(raw_status(locked), 429) << "locked out, whatever the token";
  EXPECT_GE(std::stoi(header_of(locked, "Retry-After")), 1);
  EXPECT_EQ(raw_status(admin_get("127.0.0.3", kAdmin)), 200) << "the researcher elsewhere";
  EXPECT_EQ(raw_status(raw_http(s.http->port(), enroll_request(), "127.0.0.2")), 200) << "participants are not admins";

  auto store = tava::store::open_store(TempDir().db());
  tava::server::ServiceOptions options;
  options.admin_token = "0123456789abcdef";  // 64 bits
  try {
    tava::server::Service weak(short_study(), *store, options);
    ADD_FAILURE() << "a 16-character admin token was accepted";
  } catch (const tava::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("--admin-token: has 16 characters, needs 32"), std::string::npos) << e.what();
  }
}

// Point 7 (issue 25: the one-time login link instead of the token in a link): the link's code becomes an
// HttpOnly session cookie (303 to /admin: the address bar loses it), which then authorises the admin API; writes
// of the session need its CSRF token; the code opens once; no log holds the code, the cookie or the token.
TEST(Hardening, TheLoginLinkBecomesAnHttpOnlyCookie) {
  TempDir dir;
  const fs::path log = dir.path / "access.log";
  std::string code, cookie;
  {
    Server s(dir, short_study(), {}, {.threads = 4, .access_log = log.string()});
    const int port = s.http->port();
    code = s.studies->accounts().make_login_link();
    const std::string link =
        raw_http(port, "GET /admin?login=" + code + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(raw_status(link), 303) << link;
    EXPECT_EQ(header_of(link, "Location"), "/admin");
    const std::string set = header_of(link, "Set-Cookie");
    EXPECT_NE(set.find("; Path=/; Max-Age=28800; HttpOnly; SameSite=Strict"), std::string::npos) << set;
    EXPECT_EQ(set.find("Secure"), std::string::npos) << "plain HTTP";
    EXPECT_EQ(set.find(code), std::string::npos) << "a new secret, not the link's code";
    cookie = set.substr(0, set.find(';'));
    const auto with_cookie = [&](const std::string& request) {
      return raw_status(raw_http(port, request + "Cookie: other=1; " + cookie + "\r\nConnection: close\r\n\r\n"));
    };
    EXPECT_EQ(with_cookie("GET /api/admin/participants HTTP/1.1\r\nHost: x\r\n"), 200);
    EXPECT_EQ(raw_status(raw_http(port, "POST /api/admin/pilot-links HTTP/1.1\r\nHost: x\r\nCookie: " + cookie +
                                            "\r\nContent-Type: application/json\r\nContent-Length: 16\r\n"
                                            "Connection: close\r\n\r\n{\"label\":\"test\"}")),
              403)
        << "a write without the session's CSRF token (what another site's form would send)";
    const std::string csrf = tava::server::Accounts::csrf_of(cookie.substr(cookie.find('=') + 1));
    EXPECT_EQ(raw_status(raw_http(port, "POST /api/admin/pilot-links HTTP/1.1\r\nHost: x\r\nCookie: " + cookie +
                                            "\r\nX-CSRF-Token: " + csrf +
                                            "\r\nContent-Type: application/json\r\nContent-Length: 16\r\n"
                                            "Connection: close\r\n\r\n{\"label\":\"test\"}")),
              201);
    const std::string again =
        raw_http(port, "GET /admin?login=" + code + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(header_of(again, "Location"), "/admin#refused") << "the code opens once";
    EXPECT_EQ(header_of(again, "Set-Cookie"), "");
    const std::string token =
        raw_http(port, "GET /admin?token=" + kAdmin + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(raw_status(token), 200) << "the admin token in a link opens nothing: the page, without a session";
    EXPECT_EQ(header_of(token, "Set-Cookie"), "");
    EXPECT_EQ(raw_status(raw_http(port, "GET /admin HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")), 200);
  }
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"path\":\"/admin\""), std::string::npos);
  EXPECT_EQ(text.find(kAdmin), std::string::npos) << "the access log holds no token";
  EXPECT_EQ(text.find(code), std::string::npos) << "nor the link's code";
  EXPECT_EQ(text.find(cookie.substr(cookie.find('=') + 1)), std::string::npos) << "nor the cookie";
}

// Point 8: a closed admin event stream frees its slot at once (the live view survives many reloads).
TEST(Hardening, AClosedEventStreamFreesItsSlot) {
  TempDir dir;
  Server s(dir, short_study(), {.threads = 4, .max_event_streams = 2});
  const std::string open = "GET /api/admin/events HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + kAdmin + "\r\n\r\n";
  for (int reload = 0; reload < 10; ++reload) {
    {
      Conn c(s.http->port());
      c.send(open);
      const std::string r = c.response(2000ms);
      ASSERT_EQ(raw_status(r), 200) << "reload " << reload << ": " << r;
    }  // closed: its slot is free within a moment (not after the 15 s keep-alive comment)
    const auto until = Clock::now() + 2s;
    while (s.http->connections() > 0 && Clock::now() < until) std::this_thread::sleep_for(10ms);
    ASSERT_EQ(s.http->connections(), 0u) << "reload " << reload;
  }
  Conn a(s.http->port()), b(s.http->port()), c(s.http->port());
  a.send(open), b.send(open);
  EXPECT_EQ(raw_status(a.response(2000ms)), 200);
  EXPECT_EQ(raw_status(b.response(2000ms)), 200);
  c.send(open);
  EXPECT_EQ(raw_status(c.response(2000ms)), 503) << "the cap still holds";
}

namespace {

// The body of a chunked response (the whole of `raw`), or "" when its framing is not complete and valid.
std::string dechunk(const std::string& raw) {
  std::size_t at = raw.find("\r\n\r\n");
  if (at == std::string::npos) return "";
  at += 4;
  std::string body;
  while (true) {
    const auto eol = raw.find("\r\n", at);
    if (eol == std::string::npos) return "";
    const std::size_t size = std::stoul(raw.substr(at, eol - at), nullptr, 16);
    if (size == 0) return raw.compare(eol, 4, "\r\n\r\n") == 0 ? body : "";
    if (raw.size() < eol + 2 + size + 2) return "";
    body.append(raw, eol + 2, size);
    at = eol + 2 + size + 2;
  }
}

}  // namespace

// Point 8: a CSV export is sent as it is produced, one piece (≈ 64 KB) at a time: slow readers of a
// multi-MB export hold a piece each, not the export; the bytes are those of the rows, in order, framed
// chunked; a participant still gets through meanwhile.
TEST(Hardening, SlowReadersOfALargeExportHoldOnePieceEach) {
  TempDir dir;
  Server s(dir, short_study(), {.threads = 4});
  const int port = s.http->port();
  const std::string study = s.service->study_id();
  constexpr int kParticipants = 120, kItems = 200;
  const std::string response(200, 'r');
  std::string expected = tava::study::questionnaires_header();
  for (int p = 0; p < kParticipants; ++p) {
    tava::store::NewParticipant n;
    n.study = study, n.token = "slow-export-" + std::to_string(p);
    const auto enrolled = s.store->enroll(n, 1, [](const std::vector<int>&) { return 0; }).participant;
    std::vector<tava::store::QuestionnaireItem> items;
    for (int i = 1; i <= kItems; ++i) {
      items.push_back({enrolled.id, 0, "demographics", "item" + std::to_string(i), response + std::to_string(p), i});
      tava::study::append_csv(
          expected, tava::study::QuestionnaireRow{study, enrolled.id, std::nullopt, "", "demographics",
                                                  "item" + std::to_string(i), response + std::to_string(p), i});
    }
    ASSERT_TRUE(s.store->put_answer(enrolled.id, "demographics", "{}", items, enrolled.progress));
  }
  ASSERT_GT(expected.size(), std::size_t{5} << 20);
  const std::string request = "GET /api/admin/export/questionnaires.csv HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                              std::string(kAdmin) + "\r\nConnection: close\r\n\r\n";

  // A reader that takes it all: the rows, byte for byte, chunked.
  Conn whole(port);
  whole.send(request);
  ASSERT_TRUE(whole.read_until_closed(20'000ms));
  const std::string raw = whole.response(0ms);
  EXPECT_EQ(header_of(raw, "Transfer-Encoding"), "chunked");
  EXPECT_EQ(header_of(raw, "Content-Type"), "text/csv; charset=utf-8");
  EXPECT_TRUE(dechunk(raw) == expected) << "the streamed export differs from its rows (" << dechunk(raw).size()
                                        << " bytes, " << expected.size() << " expected)";

  // HTTP/1.0: no chunked framing, the bytes until the server closes.
  const std::string http10 =
      raw_http(port, "GET /api/admin/export/questionnaires.csv HTTP/1.0\r\nAuthorization: Bearer " +
                         std::string(kAdmin) + "\r\n\r\n");
  EXPECT_EQ(header_of(http10, "Transfer-Encoding"), "");
  const auto body_at = http10.find("\r\n\r\n");
  EXPECT_TRUE(body_at != std::string::npos && http10.substr(body_at + 4) == expected) << "HTTP/1.0";

  // Slow readers, each from its own address: a few bytes every 100 ms.
  constexpr int kReaders = 8;
  const double before = rss_mb();
  std::vector<Conn> readers;
  for (int i = 0; i < kReaders; ++i) {
    readers.emplace_back(port, "127.0.0." + std::to_string(10 + i));
    ASSERT_TRUE(readers.back().send(request));
  }
  double peak = before;
  for (int round = 0; round < 15; ++round) {
    std::this_thread::sleep_for(100ms);
    for (auto& r : readers) {
      char few[16];
      EXPECT_GT(::recv(r.fd(), few, sizeof few, MSG_DONTWAIT), 0) << "a slow reader was cut off";
    }
    peak = std::max(peak, rss_mb());
  }
  // A participant meanwhile.
  EXPECT_EQ(raw_status(raw_http(port, enroll_request(), "127.0.0.3")), 200);
  const double growth = peak - before;
  std::printf("RSS growth with %d slow readers of a %.1f MB export: %.1f MB\n", kReaders,
              static_cast<double>(expected.size()) / 1e6, growth);
  // Whole exports held per reader would be kReaders × the export (≥ 40 MB); one piece each is < 1 MB.
  // Under ASan freed memory stays in its quarantine, so RSS says nothing there: the bound is checked in the
  // release build (the bytes and the participant above are checked in both).
#if !defined(__SANITIZE_ADDRESS__)
  EXPECT_LT(growth, 8.0) << "the slow readers hold the export";
#endif
}

// Point 8: events.csv, streamed one participant at a time, has the bytes of the whole study's events read at
// once (by participant, then order of storing), the excluded participant's too, though the events were stored
// interleaved across participants and span several pieces.
TEST(Hardening, StreamedEventsExportHasTheStudysEventsInOrder) {
  TempDir dir;
  Server s(dir, short_study(), {.threads = 4});
  const std::string study = s.service->study_id();
  std::vector<std::string> ids;
  for (int p = 0; p < 40; ++p) {
    tava::store::NewParticipant n;
    n.study = study, n.token = "events-export-" + std::to_string(p);
    ids.push_back(s.store->enroll(n, 1, [](const std::vector<int>&) { return 0; }).participant.id);
  }
  ASSERT_TRUE(s.store->set_excluded(ids[7], true));
  const std::string detail = "{\"note\":\"" + std::string(400, 'd') + "\"}";
  for (int round = 0; round < 3; ++round) {
    for (std::size_t p = ids.size(); p-- > 0;) {  // the later participants' events stored first
      std::vector<tava::store::EventRecord> events;
      for (int e = 0; e < 3; ++e) events.push_back({ids[p], 0, "", 100.0 * e, round + 1, e, "page_hidden", detail});
      ASSERT_TRUE(s.store->append_events(ids[p], events));
    }
  }
  std::string expected = tava::study::events_header();
  for (const auto& e : s.store->study_events(study)) {
    tava::study::EventRow row{study, e.participant, e.at, e.client_ms, e.mission, std::nullopt, e.event, e.detail};
    if (e.site > 0) row.site = e.site;
    tava::study::append_csv(expected, row);
  }
  ASSERT_GT(expected.size(), 2 * tava::server::kExportPiece);
  const std::string streamed = s.csv("events.csv");
  EXPECT_TRUE(streamed == expected) << streamed.size() << " bytes, " << expected.size() << " expected";
  EXPECT_NE(streamed.find(ids[7]), std::string::npos) << "the excluded participant's events";
}

// Security tests, written as an attacker would try: guessed and borrowed tokens, admin calls without or with a
// wrong token, oversized bodies, path traversal with encoded dots and slashes, SQL injection in every text
// field (then the database is checked intact), and the security headers on every kind of response.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <bitset>
#include <set>

#include "harness.hpp"

using namespace harness;

namespace {

std::string header_of(const std::string& raw, const std::string& name) {
  const auto end = raw.find("\r\n\r\n");
  const std::string head = raw.substr(0, end);
  std::string lower = head, key = name;
  for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (auto& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto at = lower.find("\r\n" + key + ":");
  if (at == std::string::npos) return "";
  const auto from = at + 2 + key.size() + 1, to = head.find("\r\n", from);
  std::string v = head.substr(from, to == std::string::npos ? std::string::npos : to - from);
  while (!v.empty() && v.front() == ' ') v.erase(v.begin());
  return v;
}
std::size_t header_count(const std::string& raw, const std::string& name) {
  std::string lower = raw.substr(0, raw.find("\r\n\r\n")), key = "\r\n" + name + ":";
  for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (auto& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::size_t n = 0;
  for (auto at = lower.find(key); at != std::string::npos; at = lower.find(key, at + 1)) ++n;
  return n;
}
std::string raw_get(int port, const std::string& path, const std::string& extra = "") {
  return raw_http(port, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra + "Connection: close\r\n\r\n");
}

}  // namespace

TEST(Security, TokensAre128RandomBitsAndDistinct) {
  TempDir dir;
  Server s(dir);
  std::set<std::string> tokens;
  std::vector<int> ones(128, 0);
  int total = 0;
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    const std::string t = enroll_token(s);
    ASSERT_EQ(t.size(), 32u) << t;
    ASSERT_EQ(t.find_first_not_of("0123456789abcdef"), std::string::npos) << t;
    tokens.insert(t);
    for (int k = 0; k < 32; ++k) {
      const int nibble = std::stoi(t.substr(static_cast<std::size_t>(k), 1), nullptr, 16);
      for (int b = 0; b < 4; ++b) {
        const int bit = (nibble >> b) & 1;
        ones[static_cast<std::size_t>(4 * k + b)] += bit;
        total += bit;
      }
    }
  }
  EXPECT_EQ(tokens.size(), static_cast<std::size_t>(n));
  // 25,600 bits: 12,800 ones expected, σ = 80; every bit position used (σ ≈ 7 around 100 of 200).
  EXPECT_GT(total, 12800 - 5 * 80);
  EXPECT_LT(total, 12800 + 5 * 80);
  for (int k = 0; k < 128; ++k) {
    EXPECT_GT(ones[static_cast<std::size_t>(k)], 50) << "bit " << k << " is nearly always 0";
    EXPECT_LT(ones[static_cast<std::size_t>(k)], 150) << "bit " << k << " is nearly always 1";
  }
  const std::string admin = s.service->admin_token();
  EXPECT_EQ(admin, kAdmin);
  EXPECT_GE(tava::server::random_token().size(), 32u);
}

// What tokens_equal decides (its constant time is by construction: every byte of the longer string is read;
// timing is not measured here, it would be flaky on a shared machine).
TEST(Security, TokenComparisonIsExactForPrefixesExtensionsCaseAndNulBytes) {
  using tava::server::tokens_equal;
  const std::string t = "4d3dd50236723186a6cfce09175c7ef3";
  EXPECT_TRUE(tokens_equal(t, t));
  EXPECT_TRUE(tokens_equal("", ""));
  EXPECT_FALSE(tokens_equal(t, "5" + t.substr(1)));      // first byte
  EXPECT_FALSE(tokens_equal(t, t.substr(0, 31) + "4"));  // last byte
  EXPECT_FALSE(tokens_equal(t, t.substr(0, 31)));        // a prefix
  EXPECT_FALSE(tokens_equal(t, t + "0"));                // an extension
  EXPECT_FALSE(tokens_equal(t, ""));
  EXPECT_FALSE(tokens_equal(std::string("a\0b", 3), std::string("a\0c", 3)));
  EXPECT_FALSE(tokens_equal(std::string("ab\0", 3), "ab"));  // zero padding is not equality
  std::string upper = t;
  for (auto& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  EXPECT_FALSE(tokens_equal(t, upper));
}

TEST(Security, GuessedOrAlteredTokensReachNothing) {
  TempDir dir;
  Server s(dir);
  const std::string token = enroll_token(s);
  pass_intro(s, token);
  std::string upper = token;
  for (auto& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  // (Trailing blanks are not part of an HTTP header value, so "token " is the token itself.)
  std::vector<std::string> guesses{token.substr(0, 31),
                                   token + "0",
                                   token.substr(1),
                                   upper,
                                   " " + token,
                                   token + "%20",
                                   "' OR '1'='1",
                                   "%",
                                   "*",
                                   std::string(32, '0'),
                                   std::string(4096, 'a')};
  for (int i = 0; i < 300; ++i) guesses.push_back(tava::server::random_token());
  for (const auto& g : guesses) {
    const Reply r = s.get("/api/state", g);
    ASSERT_EQ(r.status, 401) << "token '" << g.substr(0, 40) << "' → " << r.text;
    EXPECT_EQ(r.json.value("code", ""), "unauthorized");
    EXPECT_EQ(r.text.find("p00001"), std::string::npos);
  }
  // Not as a query parameter, not without "Bearer ", not as another scheme.
  EXPECT_EQ(s.get("/api/state?token=" + token).status, 401);
  const int port = s.http->port();
  EXPECT_EQ(raw_status(raw_get(port, "/api/state", "Authorization: " + token + "\r\n")), 401);
  EXPECT_EQ(raw_status(raw_get(port, "/api/state", "Authorization: Basic " + token + "\r\n")), 401);
  EXPECT_EQ(raw_status(raw_get(port, "/api/state", "Authorization: Bearer " + token + "\r\n")), 200);
}

// Two servers on one database, as two processes on PostgreSQL would be: a participant enrolled by one is
// found by the other (the unknown token makes it index the participants enrolled since its last look), again
// after more enrolments, and a guess stays unknown on both.
TEST(Security, AnotherServersParticipantsAreFoundAndGuessesStayUnknown) {
  TempDir dir;
  Server a(dir), b(dir);
  const std::string guess(32, 'a');
  EXPECT_EQ(a.get("/api/state", guess).status, 401);
  const std::string first = enroll_token(b);
  EXPECT_EQ(a.get("/api/state", first).json.value("step", ""), "consent");
  EXPECT_EQ(a.get("/api/state", guess).status, 401);
  const std::string second = enroll_token(b), third = enroll_token(a);
  EXPECT_EQ(a.get("/api/state", second).json.value("participant", ""), "p00002");
  EXPECT_EQ(b.get("/api/state", third).json.value("participant", ""), "p00003");
  ASSERT_EQ(b.post("/api/consent", first, {{"accept", true}}).status, 200);
  EXPECT_EQ(a.get("/api/state", first).json.value("step", ""), "demographics");  // the store is the truth
  EXPECT_EQ(b.get("/api/state", guess).status, 401);
}

TEST(Security, AParticipantsTokenReachesOnlyThatParticipant) {
  TempDir dir;
  Server s(dir);
  const std::string alice = enroll_token(s, {{"PROLIFIC_PID", "alice"}});
  const std::string bob = enroll_token(s, {{"PROLIFIC_PID", "bob"}});
  pass_intro(s, alice);
  pass_intro(s, bob);
  ASSERT_EQ(s.post("/api/missions/1/start", alice, {{"preference_health", 0.9}, {"initial_trust", 0.8}}).status, 200);
  ASSERT_EQ(s.post("/api/missions/1/sites/1/choice", alice, {{"action", 1}, {"decision_ms", 777}}).status, 200);
  const std::string alice_state = s.get("/api/state", alice).text;
  ASSERT_NE(alice_state.find("p00001"), std::string::npos);

  // Bob's token on every participant endpoint: Bob's own data or an error, never Alice's.
  const std::vector<std::pair<std::string, std::string>> calls{
      {"GET", "/api/state"},
      {"GET", "/api/missions/1/sites/1"},
      {"POST", "/api/missions/1/sites/1/choice"},
      {"POST", "/api/missions/1/sites/1/trust"},
      {"POST", "/api/missions/1/start"},
      {"POST", "/api/missions/1/questionnaire"},
      {"POST", "/api/complete"},
      {"GET", "/api/admin/participants/p00001/trust"},
      {"GET", "/api/admin/participants"},
      {"GET", "/api/admin/export/trials.csv"},
  };
  for (const auto& [method, path] : calls) {
    const Reply r = s.call(method, path, bob, method == "POST" ? R"({"trust_report": 0.1})" : "");
    EXPECT_EQ(r.text.find("p00001"), std::string::npos) << method << " " << path << " → " << r.text;
    EXPECT_EQ(r.text.find("777"), std::string::npos) << method << " " << path;
  }
  EXPECT_EQ(s.get("/api/state", alice).text, alice_state) << "Bob changed nothing of Alice's";
  // Enrolling with Bob's token in the header does not return Alice either.
  const Reply again = s.post("/api/studies/test-study/enroll", bob, {{"recruitment", {{"PROLIFIC_PID", "mallory"}}}});
  EXPECT_EQ(again.json.value("participant", ""), "p00003");

  // Agents: another agent's token and a participant's token are refused.
  const Json a1 =
      s.post("/api/agent/sessions", kAgentKey,
             {{"study", "test-study"}, {"strategy", "non-learner"}, {"initial_trust", 0.5}, {"participant", "u1"}})
          .json;
  const Json a2 =
      s.post("/api/agent/sessions", kAgentKey,
             {{"study", "test-study"}, {"strategy", "non-learner"}, {"initial_trust", 0.5}, {"participant", "u2"}})
          .json;
  const std::string base = "/api/agent/sessions/" + a1["agent_id"].get<std::string>();
  EXPECT_EQ(s.get(base, a2["token"]).status, 403);
  EXPECT_EQ(s.get(base, alice).status, 403);
  EXPECT_EQ(s.get(base, "").status, 401);
  EXPECT_EQ(s.post(base + "/recommend", a2["token"], {{"site", 1}, {"after_scan", 0.5}}).status, 403);
  EXPECT_EQ(s.get(base, a1["token"]).status, 200);
}

TEST(Security, AdminEndpointsNeedTheAdminToken) {
  TempDir dir;
  // The answer to each wrong token, the per-address lock-out aside (Hardening.WrongAdminTokensAreLimitedPerAddress).
  Server s(dir, short_study(), {}, {.threads = 8, .admin_free_tries = 1000});
  const std::string participant = enroll_token(s);
  std::string upper = kAdmin;
  for (auto& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const std::vector<std::string> wrong{"",
                                       participant,
                                       kAdmin.substr(0, kAdmin.size() - 1),
                                       kAdmin + "x",
                                       kAdmin.substr(0, kAdmin.size() - 1) + "8",
                                       upper,
                                       "admin",
                                       "' OR 1=1 --"};
  const std::vector<std::pair<std::string, std::string>> calls{
      {"GET", "/api/admin/participants"},
      {"GET", "/api/admin/participants/p00001/trust"},
      {"POST", "/api/admin/participants/p00001/exclude"},
      {"GET", "/api/admin/export/missions.csv"},
      {"GET", "/api/admin/export/trials.csv"},
      {"GET", "/api/admin/export/questionnaires.csv"},
      {"GET", "/api/admin/report"},
      {"GET", "/api/admin/events"},
  };
  for (const auto& [method, path] : calls) {
    for (const auto& t : wrong) {
      const Reply r = s.call(method, path, t, R"({"excluded": true})");
      EXPECT_EQ(r.status, 401) << method << " " << path << " with '" << t << "'";
      EXPECT_EQ(r.json.value("code", ""), "unauthorized");
      if (method == "GET" && !t.empty()) {
        EXPECT_EQ(s.get(path + "?token=" + t).status, 401) << path;
      }
    }
  }
  EXPECT_FALSE(s.store->participant("p00001")->excluded) << "no refused call changed anything";
  EXPECT_EQ(s.get("/api/admin/participants", kAdmin).status, 200);
  EXPECT_EQ(s.get("/api/admin/participants?token=" + kAdmin).status, 401) << "no admin secret in a URL";
}

TEST(Security, OversizedAndMalformedRequestsAreRefused) {
  TempDir dir;
  Server s(dir);
  const std::string token = enroll_token(s);
  const int port = s.http->port();
  const std::string big(2u << 20, 'x');  // 2 MiB > the 1 MiB limit
  const std::string head = "POST /api/consent HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + token +
                           "\r\nContent-Type: application/json\r\nConnection: close\r\n";
  const std::string r1 = raw_http(port, head + "Content-Length: " + std::to_string(big.size()) + "\r\n\r\n" + big);
  EXPECT_EQ(raw_status(r1), 413) << r1.substr(0, 200);
  EXPECT_NE(r1.find("\"too_large\""), std::string::npos) << r1.substr(0, 400);
  EXPECT_EQ(header_of(r1, "Cache-Control"), "no-store");
  // A Content-Length far beyond the limit with no body at all: refused at once, nothing read.
  EXPECT_EQ(raw_status(raw_http(port, head + "Content-Length: 99999999999\r\n\r\n")), 413);
  // Chunked: the body grows past the limit (refused with 413 as soon as it does, never read whole).
  std::string chunked = head + "Transfer-Encoding: chunked\r\n\r\n";
  for (int i = 0; i < 18; ++i) chunked += "10000\r\n" + std::string(0x10000, ' ') + "\r\n";
  chunked += "0\r\n\r\n";
  EXPECT_EQ(raw_status(raw_http(port, chunked)), 413);
  // A valid body just under the limit but padded with spaces is fine JSON: accepted.
  const std::string padded = "{\"accept\": true" + std::string((1u << 20) - 100, ' ') + "}";
  EXPECT_EQ(raw_status(raw_http(port, head + "Content-Length: " + std::to_string(padded.size()) + "\r\n\r\n" + padded)),
            200);
  // Garbage instead of HTTP.
  EXPECT_EQ(raw_status(raw_http(port, "HELLO\r\n\r\n")), 400);
  EXPECT_EQ(s.get("/api/state", token).json["step"], "demographics");
  EXPECT_EQ(s.store->participants("test-study").size(), 1u);
}

// Found by fuzz_server_api: bytes that are not UTF-8 in a body or a path, and a number beyond double's
// range, made the API throw (500). Each is a 4xx with a JSON error now, and changes nothing.
TEST(Security, NonUtf8AndOverflowingInputAreClientErrors) {
  TempDir dir;
  Server s(dir);
  const std::string token = enroll_token(s);
  const int port = s.http->port();
  const auto post = [&](const std::string& path, const std::string& body) {
    return raw_http(port, "POST " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + token +
                              "\r\nContent-Type: application/json\r\nConnection: close\r\nContent-Length: " +
                              std::to_string(body.size()) + "\r\n\r\n" + body);
  };
  const std::string bad_utf8 = post("/api/consent", "\xd0");
  EXPECT_EQ(raw_status(bad_utf8), 400) << bad_utf8.substr(0, 300);
  EXPECT_NE(bad_utf8.find("\"error\""), std::string::npos);
  const std::string bad_path = raw_http(port, "GET /api/%D0 HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(raw_status(bad_path), 404) << bad_path.substr(0, 300);
  EXPECT_EQ(raw_status(post("/api/consent", "{\"accept\": true}")), 200);
  const std::string huge = post("/api/demographics", "{\"age\": 1e400}");
  EXPECT_EQ(raw_status(huge), 400) << huge.substr(0, 300);
  EXPECT_EQ(s.get("/api/state", token).json["step"], "demographics");
}

TEST(Security, StaticFilesCannotEscapeTheWebRoot) {
  TempDir dir;
  fs::create_directories(dir.path / "outside");
  std::ofstream(dir.path / "outside" / "other.txt") << "TOP-SECRET too";
  fs::create_symlink(dir.path / "secret.txt", dir.path / "web" / "participant" / "link.txt");
  fs::create_directory_symlink(dir.path / "outside", dir.path / "web" / "participant" / "linkdir");
  Server s(dir);
  const int port = s.http->port();
  ASSERT_EQ(raw_status(raw_get(port, "/static/participant/app.js")), 200);
  const std::vector<std::string> attacks{
      "/static/../secret.txt",
      "/static/%2e%2e/secret.txt",
      "/static/%2E%2E/secret.txt",
      "/static/%2e%2e%2fsecret.txt",
      "/static/..%2fsecret.txt",
      "/static/.%2e/secret.txt",
      "/static/%2e%2e%5csecret.txt",
      "/static/..%5csecret.txt",
      "/static/%252e%252e/secret.txt",
      "/static/%252e%252e%252fsecret.txt",
      "/static/....//secret.txt",
      "/static/participant/../../secret.txt",
      "/static/participant/%2e%2e/%2e%2e/secret.txt",
      "/static/%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
      "/static//etc/passwd",
      "/static/%2fetc%2fpasswd",
      "/static/%2F..%2F..%2Fsecret.txt",
      "/static/" + dir.path.string() + "/secret.txt",
      "/static/participant/link.txt",
      "/static/participant/linkdir/other.txt",
      "/static/participant/app.js%00/../../secret.txt",
      "/static/%c0%ae%c0%ae/secret.txt",
      "/static/%u002e%u002e/secret.txt",
      "/s/..%2f..%2fsecret.txt",
      "/admin/../secret.txt",
      "/../secret.txt",
      "/%2e%2e/secret.txt",
  };
  for (const auto& path : attacks) {
    const std::string r = raw_get(port, path);
    EXPECT_NE(raw_status(r), 200) << path;
    EXPECT_EQ(r.find("TOP-SECRET"), std::string::npos) << path << " leaked: " << r.substr(0, 300);
    EXPECT_EQ(r.find("root:"), std::string::npos) << path;
  }
}

TEST(Security, SqlInjectionInEveryTextFieldIsStoredAsText) {
  TempDir dir;
  Server s(dir);
  const std::vector<std::string> payloads{"'; DROP TABLE participants; --",
                                          "\" OR 1=1 --",
                                          "x'); DELETE FROM trials; --",
                                          "1; UPDATE participants SET excluded = 1",
                                          "%' OR '%'='",
                                          "Robert'); DROP TABLE answers;--",
                                          "' UNION SELECT token FROM participants --",
                                          "ʼ OR ʼ1ʼ=ʼ1",
                                          "\\'; ATTACH DATABASE '/tmp/x.db' AS x; --"};
  // An honest participant whose data must survive.
  const std::string honest = enroll_token(s, {{"PROLIFIC_PID", "honest"}});
  pass_intro(s, honest);
  ASSERT_EQ(s.post("/api/missions/1/start", honest, {{"preference_health", 0.6}, {"initial_trust", 0.5}}).status, 200);
  ASSERT_EQ(s.post("/api/missions/1/sites/1/choice", honest, {{"action", 0}}).status, 200);
  ASSERT_EQ(s.post("/api/missions/1/sites/1/trust", honest, {{"trust_report", 0.42}}).status, 200);
  const std::string trials_before = s.get("/api/admin/export/trials.csv", kAdmin).text;

  // Recruitment ids are printable ASCII (docs/api.md): a payload with other characters is refused there (400)
  // (and its ASCII part is sent instead, without the spaces around it, which are trimmed).
  const auto ascii = [](const std::string& x) {
    std::string out;
    for (unsigned char c : x) {
      if (c >= 0x20 && c < 0x7f) out += static_cast<char>(c);
    }
    while (!out.empty() && out.front() == ' ') out.erase(out.begin());
    return out;
  };
  int k = 0;
  for (const auto& x : payloads) {
    ++k;
    // Every recruitment id and every demographics text.
    Json rec = Json::object();
    for (const char* key : {"PROLIFIC_PID", "STUDY_ID", "SESSION_ID", "workerId", "assignmentId", "hitId"}) {
      rec[key] = x + std::to_string(k);
    }
    if (ascii(x) != x) {
      EXPECT_EQ(s.post("/api/studies/test-study/enroll", "", {{"recruitment", rec}}).status, 400) << x;
      for (auto it = rec.begin(); it != rec.end(); ++it) *it = ascii(x) + std::to_string(k);
    }
    const Reply e = s.post("/api/studies/test-study/enroll", "", {{"recruitment", rec}});
    ASSERT_EQ(e.status, 200) << x;
    const std::string t = e.json["token"];
    ASSERT_EQ(s.post("/api/consent", t, {{"accept", true}}).status, 200);
    // A choice item takes only its options (the payload is refused there); a free-text item stores it.
    Json d = demographics();
    d["demographics"]["gender"] = x;
    EXPECT_EQ(s.post("/api/demographics", t, d).status, 400) << x;
    d = demographics();
    d["demographics"]["nationality"] = x;
    ASSERT_EQ(s.post("/api/demographics", t, d).status, 200) << x;
    // Comprehension answers and question ids (refused or wrong, never executed).
    Json wrong = comprehension_answers();
    wrong[wrong.begin().key()] = x;
    EXPECT_EQ(s.post("/api/instructions", t, {{"comprehension", wrong}}).status, 400) << "not one of the options";
    EXPECT_EQ(s.post("/api/instructions", t, {{"comprehension", {{x, "a"}}}}).status, 400);
    // Path parameters, query parameters, tokens, agent fields.
    EXPECT_EQ(s.post("/api/studies/" + x + "/enroll", "", Json::object()).status, 404);
    EXPECT_EQ(s.get("/api/admin/participants/" + x + "/trust", kAdmin).status, 404);
    EXPECT_EQ(s.post("/api/admin/participants/" + x + "/exclude", kAdmin, {{"excluded", true}}).status, 404);
    EXPECT_EQ(s.get("/api/admin/export/" + x, kAdmin).status, 404);
    EXPECT_EQ(s.get("/api/admin/export/trials.csv?pilot=" + x, kAdmin).status, 400);
    EXPECT_EQ(s.get("/api/state", x).status, 401);
    EXPECT_EQ(s.get("/api/agent/sessions/" + x, x).status, 404);
    const Reply agent =
        s.post("/api/agent/sessions", kAgentKey,
               {{"study", "test-study"}, {"strategy", "non-learner"}, {"initial_trust", 0.5}, {"participant", x}});
    EXPECT_EQ(agent.status, 201) << agent.text;
    EXPECT_EQ(s.post("/api/agent/sessions", kAgentKey,
                     {{"study", x}, {"strategy", "non-learner"}, {"initial_trust", 0.5}, {"participant", "p"}})
                  .status,
              404);
    EXPECT_EQ(s.post("/api/agent/sessions", kAgentKey,
                     {{"study", "test-study"}, {"strategy", x}, {"initial_trust", 0.5}, {"participant", "p"}})
                  .status,
              400);
  }

  // The database is intact: integrity, every table, the honest participant's rows, and the payloads stored
  // verbatim as text.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(dir.db().c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  const auto scalar = [&](const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql << ": " << sqlite3_errmsg(db);
    std::string out;
    if (st != nullptr && sqlite3_step(st) == SQLITE_ROW) {
      const auto* p = sqlite3_column_text(st, 0);
      out = p ? reinterpret_cast<const char*>(p) : "";
    }
    sqlite3_finalize(st);
    return out;
  };
  EXPECT_EQ(scalar("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(scalar("SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name IN ('studies', 'participants', "
                   "'answers', 'missions', 'trials', 'questionnaire_items', 'agents', 'agent_sites')"),
            "8");
  EXPECT_EQ(scalar("SELECT COUNT(*) FROM participants"), std::to_string(1 + payloads.size()));
  EXPECT_EQ(scalar("SELECT COUNT(*) FROM participants WHERE excluded <> 0"), "0");
  EXPECT_EQ(scalar("SELECT COUNT(*) FROM trials"), "1");
  EXPECT_EQ(scalar("SELECT trust_report FROM trials"), "0.42");
  EXPECT_EQ(scalar("SELECT COUNT(*) FROM agents"), std::to_string(payloads.size()));
  EXPECT_EQ(
      scalar("SELECT COUNT(*) FROM questionnaire_items WHERE instrument = 'demographics' AND item = 'nationality'"),
      std::to_string(1 + payloads.size()));
  sqlite3_close(db);
  std::size_t verbatim = 0;
  for (std::size_t i = 0; i < payloads.size(); ++i) {
    const auto p =
        s.store->participant("p" + std::string(5 - std::to_string(i + 2).size(), '0') + std::to_string(i + 2));
    ASSERT_TRUE(p);
    EXPECT_EQ(Json::parse(p->recruitment)["hitId"], ascii(payloads[i]) + std::to_string(i + 1));
    for (const auto& q : s.store->questionnaire_items(p->id))
      verbatim += q.item == "nationality" && q.response == payloads[i];
  }
  EXPECT_EQ(verbatim, payloads.size());
  EXPECT_EQ(s.get("/api/admin/export/trials.csv", kAdmin).text, trials_before);
  // The CSV export quotes them (one row per item, the payload as one field).
  const std::string q = s.get("/api/admin/export/questionnaires.csv", kAdmin).text;
  EXPECT_NE(q.find(",demographics,nationality,\"\"\" OR 1=1 --\",4\n"), std::string::npos) << q.substr(0, 2000);
}

TEST(Security, SecurityHeadersOnEveryKindOfResponse) {
  TempDir dir;
  Server s(dir);
  const int port = s.http->port();
  const std::string token = enroll_token(s);
  const std::string big(2u << 20, 'x');
  struct Case {
    std::string what, request;
    bool data;  // a data response: never cached
  };
  const std::vector<Case> cases{
      {"participant page", "GET /s/test-study HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n", false},
      {"admin page", "GET /admin HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n", false},
      {"static file", "GET /static/participant/app.js HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n", false},
      {"missing file", "GET /static/nope.js HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n", false},
      {"no route", "GET /nothing/here HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n", false},
      {"api state",
       "GET /api/state HTTP/1.1\r\nHost: h\r\nAuthorization: Bearer " + token + "\r\nConnection: close\r\n\r\n", true},
      {"api error", "GET /api/state HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n", true},
      {"api 404", "GET /api/nothing HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n", true},
      {"csv export",
       "GET /api/admin/export/trials.csv HTTP/1.1\r\nHost: h\r\nAuthorization: Bearer " + kAdmin +
           "\r\nConnection: close\r\n\r\n",
       true},
      {"report",
       "GET /api/admin/report HTTP/1.1\r\nHost: h\r\nAuthorization: Bearer " + kAdmin + "\r\nConnection: close\r\n\r\n",
       true},
      {"413",
       "POST /api/consent HTTP/1.1\r\nHost: h\r\nContent-Length: " + std::to_string(big.size()) +
           "\r\nConnection: close\r\n\r\n" + big,
       true},
  };
  for (const auto& c : cases) {
    const std::string r = raw_http(port, c.request);
    ASSERT_NE(raw_status(r), 0) << c.what;
    const std::string csp = header_of(r, "Content-Security-Policy");
    EXPECT_NE(csp.find("frame-ancestors 'none'"), std::string::npos) << c.what << ": " << csp;
    EXPECT_NE(csp.find("default-src 'self'"), std::string::npos) << c.what;
    EXPECT_NE(csp.find("object-src 'none'"), std::string::npos) << c.what;
    EXPECT_EQ(csp.find("unsafe-eval"), std::string::npos) << c.what;
    EXPECT_EQ(header_of(r, "X-Content-Type-Options"), "nosniff") << c.what;
    EXPECT_EQ(header_of(r, "Referrer-Policy"), "no-referrer") << c.what;
    EXPECT_EQ(header_of(r, "X-Frame-Options"), "DENY") << c.what;
    EXPECT_EQ(header_count(r, "Content-Security-Policy"), 1u) << c.what;
    EXPECT_LE(header_count(r, "Cache-Control"), 1u) << c.what;
    if (c.data) {
      EXPECT_EQ(header_of(r, "Cache-Control"), "no-store") << c.what;
    }
  }
}

// Admin accounts (docs/api.md, "Admin accounts"): roles per route, login and sessions, CSRF, the one-time
// password and login link, the per-address login limit and the audit log — as an attacker would try them, with
// real bytes over loopback (raw_http: several source addresses 127.0.0.x), on both stores.
#include <gtest/gtest.h>
#include <httplib.h>

#include <regex>
#include <set>

#include "harness.hpp"
#include "tava/server/admin_routes.hpp"
#include "tava/server/api.hpp"

using namespace harness;
using tava::server::Accounts;
using tava::server::Role;

namespace {

struct Answer {
  int status = 0;
  std::string head, body;
  Json json;
  // The value of a response header (first one, name case-insensitive), "" when absent.
  [[nodiscard]] std::string header(const std::string& name) const {
    const std::regex re("\r\n" + name + ": ([^\r]*)", std::regex::icase);
    std::smatch m;
    return std::regex_search(head, m, re) ? m[1].str() : "";
  }
};

Answer send(int port, const std::string& method, const std::string& path, const std::string& headers,
            const std::string& body = "", const std::string& from = "") {
  std::string request = method + " " + path + " HTTP/1.1\r\nHost: h\r\nConnection: close\r\n" + headers;
  if (!body.empty() || method == "POST") {
    request += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  }
  const std::string raw = raw_http(port, request + "\r\n" + body, from);
  Answer a;
  a.status = raw_status(raw);
  const auto end = raw.find("\r\n\r\n");
  a.head = raw.substr(0, end);
  if (end != std::string::npos) a.body = raw.substr(end + 4);
  a.json = Json::parse(a.body, nullptr, false);
  return a;
}

// A browser of the dashboard: its session cookie and CSRF token, from one loopback address.
struct Browser {
  explicit Browser(int p, std::string source = "127.0.0.1") : port(p), from(std::move(source)) {}
  int port;
  std::string from;
  std::string cookie, csrf;

  Answer login(const std::string& name, const std::string& password) {
    Answer a = send(port, "POST", "/api/admin/login", "", Json{{"name", name}, {"password", password}}.dump(), from);
    take(a);
    return a;
  }
  void take(const Answer& a) {
    static const std::regex re("tava_admin=([0-9a-f]+);");
    std::smatch m;
    const std::string set = a.header("Set-Cookie");
    if (a.status < 400 && std::regex_search(set, m, re)) cookie = m[1].str();
    if (a.status < 400 && a.json.is_object() && a.json.contains("csrf")) csrf = a.json["csrf"];
  }
  [[nodiscard]] std::string cookie_header() const {
    return cookie.empty() ? "" : "Cookie: tava_admin=" + cookie + "\r\n";
  }
  Answer get(const std::string& path) const { return send(port, "GET", path, cookie_header(), "", from); }
  Answer post(const std::string& path, const Json& body, bool with_csrf = true) const {
    return send(port, "POST", path, cookie_header() + (with_csrf ? "X-CSRF-Token: " + csrf + "\r\n" : ""), body.dump(),
                from);
  }
  // Logs in with the one-time password and sets `password`.
  void sign_in(const std::string& name, const std::string& one_time, const std::string& password) {
    const Answer first = login(name, one_time);
    ASSERT_EQ(first.status, 200) << first.body;
    ASSERT_TRUE(first.json["must_change_password"].get<bool>());
    const Answer changed = post("/api/admin/password", {{"password", one_time}, {"new_password", password}});
    ASSERT_EQ(changed.status, 200) << changed.body;
    take(changed);
  }
};

const std::string kPassword = "correct horse battery staple";

std::string enroll_one(const Server& s) {
  const Reply r = s.post("/api/studies/test-study/enroll", "", Json{{"recruitment", Json::object()}});
  EXPECT_EQ(r.status, 200) << r.text;
  return r.json.value("participant", "");
}

class AdminAccounts : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !tava::test::postgres_test_url()) {
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
    }
  }
};

}  // namespace

INSTANTIATE_TEST_SUITE_P(Backends, AdminAccounts, ::testing::Values(Backend::sqlite, Backend::postgres),
                         [](const ::testing::TestParamInfo<Backend>& param) {
                           return tava::test::backend_name(param.param);
                         });

// Every admin route of the api has its row of admin_routes.hpp (and every row a route): one table decides.
TEST(AdminRoutes, EveryAdminRouteHasExactlyOneRow) {
  std::set<std::string> rows, routes;
  for (const auto& r : tava::server::kAdminRoutes) {
    EXPECT_TRUE(rows.insert(std::string(r.method) + " " + std::string(r.pattern)).second) << r.pattern;
  }
  for (const auto& r : tava::server::Api::route_names()) {
    if (r.find(" /api/admin/") != std::string::npos) routes.insert(r);
  }
  routes.insert("GET /api/admin/events");  // the event stream: the transport's, admitted by its row too
  EXPECT_EQ(rows, routes);
}

// A viewer reads the participants and gets 403 excluding one; the one-time password opens nothing but the
// password change, and the change ends the session it was used in.
TEST_P(AdminAccounts, ViewerReadsAndIsRefusedExcluding) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string id = enroll_one(s);
  const std::string one_time = s.studies->accounts().add("vera", Role::viewer);
  EXPECT_TRUE(std::regex_match(one_time, std::regex("([a-z2-9]{5}-){4}[a-z2-9]{5}"))) << one_time;
  Browser b{s.http->port()};
  const Answer first = b.login("vera", one_time);
  ASSERT_EQ(first.status, 200) << first.body;
  EXPECT_EQ(first.json["role"], "viewer");
  EXPECT_EQ(b.get("/api/admin/participants").status, 403) << "the one-time password opens nothing else";
  const std::string old_cookie = b.cookie;
  const Answer wrong = b.post("/api/admin/password", {{"password", "not it"}, {"new_password", kPassword}});
  EXPECT_EQ(wrong.status, 401) << "counted like a wrong login";
  EXPECT_NE(wrong.json.value("error", "").find("the current password is wrong"), std::string::npos) << wrong.body;
  const Answer weak = b.post("/api/admin/password", {{"password", one_time}, {"new_password", "short"}});
  EXPECT_EQ(weak.status, 400);
  EXPECT_NE(weak.json.value("error", "").find("new_password"), std::string::npos) << weak.body;
  const Answer changed = b.post("/api/admin/password", {{"password", one_time}, {"new_password", kPassword}});
  ASSERT_EQ(changed.status, 200) << changed.body;
  b.take(changed);
  EXPECT_NE(b.cookie, old_cookie);
  EXPECT_EQ(send(b.port, "GET", "/api/admin/participants", "Cookie: tava_admin=" + old_cookie + "\r\n").status, 401);

  const Answer list = b.get("/api/admin/participants");
  ASSERT_EQ(list.status, 200) << list.body;
  EXPECT_NE(list.body.find(id), std::string::npos);
  const Answer refused = b.post("/api/admin/participants/" + id + "/exclude", {{"excluded", true}});
  EXPECT_EQ(refused.status, 403) << refused.body;
  EXPECT_EQ(refused.json["code"], "forbidden");
  EXPECT_NE(refused.json.value("error", "").find("researcher"), std::string::npos) << refused.body;
  EXPECT_FALSE(s.store->participant(id)->excluded);
  EXPECT_EQ(b.post("/api/admin/pilot-links", {{"label", "x"}}).status, 403);
  EXPECT_EQ(b.get("/api/admin/audit").status, 403);
  EXPECT_EQ(b.login("vera", one_time).status, 401) << "the one-time password is spent";
}

// A researcher excludes and makes pilot links; the audit log records who, what and when (and the viewer's
// refused try), read by an owner.
TEST_P(AdminAccounts, ResearcherExcludesAndTheAuditLogRecordsIt) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string id = enroll_one(s);
  Browser r{s.http->port()};
  r.sign_in("rosa", s.studies->accounts().add("rosa", Role::researcher), kPassword);
  const Answer excluded = r.post("/api/admin/participants/" + id + "/exclude", {{"excluded", true}});
  ASSERT_EQ(excluded.status, 200) << excluded.body;
  EXPECT_TRUE(s.store->participant(id)->excluded);
  EXPECT_EQ(r.post("/api/admin/pilot-links", {{"label", "round 1"}}).status, 201);
  EXPECT_EQ(r.post("/api/admin/accounts", {{"name", "x"}, {"role", "viewer"}}).status, 403);
  EXPECT_EQ(r.get("/api/admin/audit").status, 403);

  const Reply audit = s.get("/api/admin/audit", kAdmin);
  ASSERT_EQ(audit.status, 200) << audit.text;
  const Json& entries = audit.json["entries"];
  const auto find = [&](const std::string& action) -> Json {
    for (const auto& e : entries) {
      if (e["action"] == action) return e;
    }
    return nullptr;
  };
  const Json e = find("POST /api/admin/participants/" + id + "/exclude");
  ASSERT_FALSE(e.is_null()) << audit.text;
  EXPECT_EQ(e["actor"], "rosa");
  EXPECT_EQ(e["status"], 200);
  EXPECT_EQ(e["client"], "127.0.0.1");
  EXPECT_EQ(Json::parse(e["detail"].get<std::string>()), (Json{{"excluded", true}}));
  EXPECT_TRUE(std::regex_match(e["at"].get<std::string>(), std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)")))
      << e["at"];
  const Json refused = find("POST /api/admin/accounts");
  ASSERT_FALSE(refused.is_null());
  EXPECT_EQ(refused["actor"], "rosa");
  EXPECT_EQ(refused["status"], 403);
  const Json password = find("POST /api/admin/password");
  ASSERT_FALSE(password.is_null());
  EXPECT_EQ(password["detail"], "") << "a body holding a password is not logged";
  EXPECT_EQ(audit.text.find(kPassword), std::string::npos);
  const Json login = find("POST /api/admin/login");
  ASSERT_FALSE(login.is_null());
  EXPECT_EQ(login["actor"], "rosa");
  // oldest first, numbered in the order written; ?after= pages on
  std::int64_t last = 0;
  for (const auto& x : entries) {
    EXPECT_GT(x["seq"].get<std::int64_t>(), last);
    last = x["seq"];
  }
  const Reply after = s.get("/api/admin/audit?after=" + std::to_string(last - 1), kAdmin);
  ASSERT_EQ(after.json["entries"].size(), 1u);
  EXPECT_EQ(s.get("/api/admin/audit?after=-1", kAdmin).status, 400);
}

// An owner manages accounts over HTTP: adds one (its one-time password in the reply), lists, resets (the old
// password and the sessions end), removes (its login is refused, its sessions end).
TEST_P(AdminAccounts, OwnerManagesAccounts) {
  TempDir dir(GetParam());
  Server s(dir);
  Browser o{s.http->port()};
  o.sign_in("olga", s.studies->accounts().add("olga", Role::owner), kPassword);
  const Answer added = o.post("/api/admin/accounts", {{"name", "vic"}, {"role", "viewer"}});
  ASSERT_EQ(added.status, 201) << added.body;
  const std::string one_time = added.json["password"];
  EXPECT_EQ(o.post("/api/admin/accounts", {{"name", "vic"}, {"role", "viewer"}}).status, 400) << "name taken";
  const Answer bad_role = o.post("/api/admin/accounts", {{"name", "w"}, {"role", "admin"}});
  EXPECT_EQ(bad_role.status, 400);
  EXPECT_NE(bad_role.json.value("error", "").find("role: 'admin' is not a role"), std::string::npos) << bad_role.body;
  const Answer list = o.get("/api/admin/accounts");
  ASSERT_EQ(list.status, 200);
  ASSERT_EQ(list.json["accounts"].size(), 2u);
  EXPECT_EQ(list.json["accounts"][1]["name"], "vic");
  EXPECT_TRUE(list.json["accounts"][1]["must_change_password"].get<bool>());
  EXPECT_EQ(list.body.find("argon2"), std::string::npos) << "no hash leaves the server";

  Browser v{s.http->port()};
  v.sign_in("vic", one_time, kPassword);
  const Answer reset = o.post("/api/admin/accounts/vic/reset", Json::object());
  ASSERT_EQ(reset.status, 200) << reset.body;
  EXPECT_EQ(v.get("/api/admin/participants").status, 401) << "a reset ends the account's sessions";
  EXPECT_EQ(Browser{s.http->port()}.login("vic", kPassword).status, 401);
  EXPECT_EQ(Browser{s.http->port()}.login("vic", reset.json["password"]).status, 200);
  EXPECT_EQ(o.post("/api/admin/accounts/nobody/reset", Json::object()).status, 404);
  ASSERT_EQ(o.post("/api/admin/accounts/vic/remove", Json::object()).status, 200);
  EXPECT_EQ(Browser{s.http->port()}.login("vic", reset.json["password"]).status, 401);
  EXPECT_EQ(o.post("/api/admin/accounts/olga/remove", Json::object()).status, 400) << "not oneself";
  EXPECT_EQ(s.store->accounts().size(), 1u);
}

// A wrong password and an unknown name: the same reply, after the same Argon2id work (one verification each).
TEST_P(AdminAccounts, WrongPasswordAndUnknownNameAnswerAlike) {
  TempDir dir(GetParam());
  Server s(dir);
  s.studies->accounts().add("ann", Role::viewer);
  Accounts& accounts = s.studies->accounts();
  const auto before = accounts.verifications();
  const Answer wrong = Browser{s.http->port()}.login("ann", "not her password");
  EXPECT_EQ(accounts.verifications(), before + 1);
  const Answer unknown = Browser{s.http->port()}.login("nobody-of-that-name", "not her password");
  EXPECT_EQ(accounts.verifications(), before + 2);
  EXPECT_EQ(wrong.status, 401);
  EXPECT_EQ(unknown.status, 401);
  EXPECT_EQ(wrong.body, unknown.body);
  EXPECT_EQ(wrong.header("Set-Cookie"), "");
  const Answer missing = send(s.http->port(), "POST", "/api/admin/login", "", R"({"name": "ann"})");
  EXPECT_EQ(missing.status, 400);
  EXPECT_NE(missing.json.value("error", "").find("password"), std::string::npos) << missing.body;
}

// Sessions: an expired one, a logged-out one and a made-up cookie are refused with 401; logout clears the
// cookie; writes of a session need its CSRF token (a missing or another session's: 403), the Bearer admin token
// needs none.
TEST_P(AdminAccounts, ExpiredSessionsLogoutAndCsrf) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string id = enroll_one(s);
  s.studies->accounts().add("res", Role::researcher);
  const std::string one_time = s.studies->accounts().reset("res");
  Browser b{s.http->port()};
  b.sign_in("res", one_time, kPassword);
  ASSERT_EQ(b.get("/api/admin/session").json["name"], "res");
  EXPECT_EQ(b.get("/api/admin/session").json["csrf"], b.csrf);

  const std::string path = "/api/admin/participants/" + id + "/exclude";
  const Answer no_csrf = b.post(path, {{"excluded", true}}, false);
  EXPECT_EQ(no_csrf.status, 403);
  EXPECT_NE(no_csrf.json.value("error", "").find("X-CSRF-Token: missing"), std::string::npos) << no_csrf.body;
  Browser other{s.http->port()};
  other.login("res", kPassword);
  Browser forged = b;
  forged.csrf = other.csrf;  // a valid token, of another session
  EXPECT_EQ(forged.post(path, {{"excluded", true}}).status, 403);
  EXPECT_FALSE(s.store->participant(id)->excluded);
  EXPECT_EQ(b.post(path, {{"excluded", true}}).status, 200);
  EXPECT_EQ(s.post(path, kAdmin, {{"excluded", false}}).status, 200) << "Bearer: no CSRF token";

  // a session whose end has passed
  const std::string stale = std::string(64, 'a');
  tava::store::AdminSessionRecord r;
  r.hash = Accounts::session_hash(stale), r.account = "res", r.expires_ms = tava::server::wall_clock_ms() - 1;
  s.store->add_admin_session(r, 0);
  const Answer expired = send(b.port, "GET", "/api/admin/participants", "Cookie: tava_admin=" + stale + "\r\n");
  EXPECT_EQ(expired.status, 401);
  EXPECT_NE(expired.json.value("error", "").find("session has ended"), std::string::npos) << expired.body;
  EXPECT_EQ(
      send(b.port, "GET", "/api/admin/participants", "Cookie: tava_admin=" + std::string(64, 'b') + "\r\n").status,
      401);

  const Answer out = b.post("/api/admin/logout", Json::object());
  EXPECT_EQ(out.status, 200);
  EXPECT_NE(out.header("Set-Cookie").find("tava_admin=; Path=/; Max-Age=0"), std::string::npos) << out.head;
  EXPECT_EQ(b.get("/api/admin/participants").status, 401);
  EXPECT_EQ(other.get("/api/admin/participants").status, 200) << "the account's other session stays";
}

// The cookie: HttpOnly, SameSite=Strict, an expiry, only its SHA-256 stored; Secure under TLS (below).
TEST_P(AdminAccounts, SessionCookieAttributes) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string one_time = s.studies->accounts().add("cora", Role::viewer);
  Browser b{s.http->port()};
  const Answer a = b.login("cora", one_time);
  ASSERT_EQ(a.status, 200);
  const std::string set = a.header("Set-Cookie");
  EXPECT_TRUE(std::regex_match(set, std::regex("tava_admin=[0-9a-f]{64}; Path=/; Max-Age=28800; HttpOnly; "
                                               "SameSite=Strict")))
      << set;
  EXPECT_EQ(a.header("Cache-Control"), "no-store");
  const auto stored = s.store->admin_session(Accounts::session_hash(b.cookie));
  ASSERT_TRUE(stored.has_value());
  EXPECT_FALSE(s.store->admin_session(b.cookie).has_value()) << "the cookie value itself is not a key";
  EXPECT_EQ(stored->account, "cora");
  EXPECT_NEAR(static_cast<double>(stored->expires_ms - tava::server::wall_clock_ms()), 8 * 3600e3, 60e3);
}

// The one-time login link (tava serve prints one; an owner makes more): opens an owner session once.
TEST_P(AdminAccounts, LoginLinkOpensOnce) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string code = s.studies->accounts().make_login_link();
  const Answer opened = send(s.http->port(), "GET", "/admin?login=" + code, "");
  EXPECT_EQ(opened.status, 303);
  EXPECT_EQ(opened.header("Location"), "/admin");
  Browser b{s.http->port()};
  b.take(opened);
  ASSERT_FALSE(b.cookie.empty()) << opened.head;
  const Answer who = b.get("/api/admin/session");
  EXPECT_EQ(who.json["role"], "owner");
  EXPECT_EQ(who.json["name"], "login-link");
  EXPECT_EQ(b.get("/api/admin/accounts").status, 200);
  const Answer again = send(s.http->port(), "GET", "/admin?login=" + code, "");
  EXPECT_EQ(again.header("Location"), "/admin#refused") << "used once";
  EXPECT_EQ(again.header("Set-Cookie"), "");
  EXPECT_EQ(send(s.http->port(), "GET", "/admin?login=" + std::string(64, '0'), "").header("Location"),
            "/admin#refused");
  // an owner makes another (the e2e tests' way in)
  const Reply made = s.post("/api/admin/login-link", kAdmin, Json::object());
  ASSERT_EQ(made.status, 201) << made.text;
  EXPECT_EQ(send(s.http->port(), "GET", made.json["path"], "").header("Location"), "/admin");
  EXPECT_EQ(s.get("/api/admin/participants?token=" + kAdmin).status, 401) << "no admin secret in a URL";
}

// Logins are limited per address: one address that keeps guessing is locked out (429 with Retry-After, even
// for the right password), while another address logs in.
TEST_P(AdminAccounts, LoginsAreRateLimitedPerAddress) {
  TempDir dir(GetParam());
  Server s(dir);
  const std::string one_time = s.studies->accounts().add("lena", Role::viewer);
  Browser guesser{s.http->port(), "127.0.0.2"};
  int tries = 0;
  Answer a;
  do {
    a = guesser.login("lena", "guess-" + std::to_string(tries));
    ++tries;
  } while (a.status == 401 && tries < 20);
  EXPECT_EQ(a.status, 429) << a.body;
  EXPECT_EQ(tries, 7) << "five free tries (ApiLimits::admin_free_tries); the sixth wrong one locks";
  EXPECT_NE(a.header("Retry-After"), "");
  EXPECT_EQ(guesser.login("lena", one_time).status, 429) << "locked, whatever the password";
  EXPECT_EQ(guesser.login("somebody-else", "x").status, 429) << "per address, not per name";
  Browser other{s.http->port(), "127.0.0.3"};
  EXPECT_EQ(other.login("lena", one_time).status, 200);
  Browser third{s.http->port(), "127.0.0.4"};
  EXPECT_EQ(third.login("lena", "wrong").status, 401);
}

// Under TLS the cookie is Secure.
TEST(AdminAccountsTls, SessionCookieIsSecureOverHttps) {
  TempDir dir;
  const fs::path cert = dir.path / "cert.pem", key = dir.path / "key.pem";
  const std::string make =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 "
      "-addext subjectAltName=IP:127.0.0.1 -keyout " +
      key.string() + " -out " + cert.string() + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(make.c_str()), 0);
  Server s(dir, short_study(), {.threads = 8, .tls_cert = cert.string(), .tls_key = key.string()});
  const std::string one_time = s.studies->accounts().add("tess", Role::viewer);
  httplib::SSLClient https("127.0.0.1", s.http->port());
  https.set_ca_cert_path(cert.string());
  https.enable_server_certificate_verification(true);
  const auto r =
      https.Post("/api/admin/login", Json{{"name", "tess"}, {"password", one_time}}.dump(), "application/json");
  ASSERT_TRUE(r) << httplib::to_string(r.error());
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_TRUE(std::regex_match(r->get_header_value("Set-Cookie"),
                               std::regex("tava_admin=[0-9a-f]{64}; Path=/; Max-Age=28800; HttpOnly; "
                                          "SameSite=Strict; Secure")))
      << r->get_header_value("Set-Cookie");
}

// The accounts are the server's, one set for every study it serves: a researcher excludes in the second study
// (?study=), its audit entry names the study; the lifecycle and a new study are the owner's (403 for the
// researcher, nothing changed); a viewer reads the studies. A load-test enrolment needs a researcher's
// credential: 401 without one, and a participant enrolled with the admin token is source = loadtest.
TEST_P(AdminAccounts, OneSetOfAccountsForEveryStudyServed) {
  TempDir dir(GetParam());
  Server s(dir);
  auto second = short_study();
  second.name = "study-two";
  s.studies->add(second);
  const Reply enrolled = s.post("/api/studies/study-two/enroll", "", Json{{"recruitment", Json::object()}});
  ASSERT_EQ(enrolled.status, 200) << enrolled.text;
  const std::string id = enrolled.json["participant"];

  Browser r{s.http->port(), "127.0.0.2"};
  r.sign_in("rosa", s.studies->accounts().add("rosa", Role::researcher), kPassword);
  EXPECT_EQ(r.post("/api/admin/participants/" + id + "/exclude", {{"excluded", true}}).status, 400)
      << "two studies served: ?study= is required";
  const Answer excluded = r.post("/api/admin/participants/" + id + "/exclude?study=study-two", {{"excluded", true}});
  ASSERT_EQ(excluded.status, 200) << excluded.body;
  EXPECT_TRUE(s.store->participant(id)->excluded);
  const Answer state = r.post("/api/admin/studies/study-two/state", {{"state", "paused"}});
  EXPECT_EQ(state.status, 403) << state.body;
  EXPECT_NE(state.json.value("error", "").find("needs the role owner"), std::string::npos) << state.body;
  EXPECT_EQ(s.studies->find("study-two")->state(), tava::server::Lifecycle::live);
  EXPECT_EQ(r.post("/api/admin/studies", {{"toml", "name = \"x\""}}).status, 403);

  Browser v{s.http->port(), "127.0.0.3"};
  v.sign_in("vera", s.studies->accounts().add("vera", Role::viewer), kPassword);
  const Answer studies = v.get("/api/admin/studies");
  ASSERT_EQ(studies.status, 200) << studies.body;
  EXPECT_EQ(studies.json["studies"].size(), 2u);
  EXPECT_EQ(v.post("/api/admin/participants/" + id + "/restore?study=study-two", Json::object()).status, 403);

  const Reply audit = s.get("/api/admin/audit", kAdmin);
  ASSERT_EQ(audit.status, 200) << audit.text;
  bool named = false;
  for (const auto& e : audit.json["entries"]) {
    if (e["action"] == "POST /api/admin/participants/" + id + "/exclude?study=study-two" && e["actor"] == "rosa" &&
        e["status"] == 200)
      named = true;
  }
  EXPECT_TRUE(named) << audit.text;

  const Json loadtest{{"recruitment", Json::object()}, {"source", "loadtest"}};
  const Reply stranger = s.post("/api/studies/test-study/enroll", "", loadtest);
  EXPECT_EQ(stranger.status, 401) << stranger.text;
  const Reply wrong = s.post("/api/studies/test-study/enroll", "not-the-admin-token-0123456789abcdef", loadtest);
  EXPECT_EQ(wrong.status, 401) << wrong.text;
  const Reply admitted = s.post("/api/studies/test-study/enroll", kAdmin, loadtest);
  ASSERT_EQ(admitted.status, 200) << admitted.text;
  EXPECT_EQ(s.store->participant(admitted.json["participant"].get<std::string>())->source, "loadtest");
}

#include "tava/server/api.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <functional>
#include <iostream>
#include <set>
#include <vector>

#include "tava/server/encode.hpp"

namespace tava::server {

namespace {

using study::JsonObject;

// A request's body as a JSON object, read key by key (its bytes passed check_json_bytes in dispatch()).
JsonObject body(const Request& q) {
  return {study::parse_strict_object(q.body, -1), "body"};
}

// A number in a path: decimal digits without a leading zero ("01", "+1", " 1" are not numbers here).
int path_integer(const std::string& what, const std::string& text, long lo, long hi) {
  long v = 0;
  const bool canonical = !text.empty() && text.size() <= 9 &&
                         text.find_first_not_of("0123456789") == std::string::npos &&
                         (text.size() == 1 || text[0] != '0');
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (!canonical || ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi) {
    throw InvalidInput(what + ": '" + brief(text) + "' is not an integer in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "] (decimal digits, no leading zero)");
  }
  return static_cast<int>(v);
}

std::vector<std::string> segments(const std::string& path) {
  std::vector<std::string> out;
  std::size_t start = 1;
  while (start <= path.size()) {
    const std::size_t end = path.find('/', start);
    out.push_back(path.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  if (!out.empty() && out.back().empty()) out.pop_back();  // trailing slash
  return out;
}

Response json_response(const Json& doc, int status = 200) {
  Response r;
  r.status = status;
  // Messages may quote bytes of a request that are not UTF-8 (a path, a body): replace them rather than throw.
  r.body = doc.dump(-1, ' ', false, Json::error_handler_t::replace);
  r.headers["Cache-Control"] = "no-store";
  return r;
}

// A service's result (results.hpp) as its reply: encoded by encode.hpp, here only.
template <class Result>
Response json_response(const Result& result, int status = 200) {
  return json_response(encode(result), status);
}

// Messages name values briefly (brief()); the cap here holds for any message, whatever it quotes.
constexpr std::size_t kMaxMessageBytes = 400;

// An error reply: {"error": message, "code": its name}, with the code's HTTP status unless `status` says another.
Response error(ErrorCode code, const std::string& message, int status = 0) {
  return json_response(
      {{"error", message.size() > kMaxMessageBytes ? message.substr(0, kMaxMessageBytes) + "…" : message},
       {"code", std::string(to_string(code))}},
      status != 0 ? status : info(code).status);
}

bool is_json_media_type(const std::string& content_type) {
  std::string type = content_type.substr(0, content_type.find(';'));
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.pop_back();
  for (auto& c : type) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return type == "application/json";
}

using Params = std::vector<std::string>;

// How a route finds its study among those served (Studies): the study in its path (enrolment), the
// participant's token, ?study=<name> (admin routes), the study its body names (an agent's creation) or the
// agent's id in its path.
enum class Scope { path_study, participant, admin, agent_key, agent_id };

struct Route {
  using Call = std::function<Response(Service&, const Request&, const Params&)>;
  Route(std::string m, const std::string& pattern, Call f)
      : method(std::move(m)), parts(segments(pattern)), call(std::move(f)) {
    scope = pattern.rfind("/api/admin/", 0) == 0          ? Scope::admin
            : pattern == "/api/agent/sessions"            ? Scope::agent_key
            : pattern.rfind("/api/agent/", 0) == 0        ? Scope::agent_id
            : pattern.find(":study") != std::string::npos ? Scope::path_study
                                                          : Scope::participant;
  }
  // A route of the participant protocol: its method and pattern from protocol.hpp's kEndpoints.
  Route(Endpoint e, Call f) : Route(std::string(info(e).method), std::string(info(e).pattern), std::move(f)) {}
  std::string method;
  std::vector<std::string> parts;  // of the pattern; ":name" segments are parameters
  Scope scope = Scope::participant;
  std::function<Response(Service&, const Request&, const Params& params)> call;
};

// The routes of the server as a whole (its studies, the admin sign-in, the health check): they get the registry.
struct StudiesRoute {
  std::string method;
  std::vector<std::string> parts;
  std::function<Response(Studies&, const Request&, const Params&)> call;
};

bool match(const std::vector<std::string>& parts, const std::vector<std::string>& path,
           std::vector<std::string>& params) {
  if (parts.size() != path.size()) return false;
  params.clear();
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (!parts[i].empty() && parts[i][0] == ':')
      params.push_back(path[i]);
    else if (parts[i] != path[i])
      return false;
  }
  return true;
}

bool pilot_query(const Request& r) {
  const auto it = r.query.find("pilot");
  if (it == r.query.end()) return false;
  if (it->second == "1" || it->second == "true") return true;
  if (it->second == "0" || it->second == "false") return false;
  throw InvalidInput("pilot: '" + it->second + "' is not 1 or 0");
}

// ?include=loadtest on the exports and the report: with the load-test participants (left out otherwise).
bool loadtest_query(const Request& r) {
  const auto it = r.query.find("include");
  if (it == r.query.end()) return false;
  if (it->second == "loadtest") return true;
  throw InvalidInput("include: '" + it->second.substr(0, 40) +
                     "' is not loadtest (the one participant group "
                     "the exports leave out unless asked for)");
}

// GET /api/state?resume=1: the page's first state call after a load that did not enrol its participant;
// ?resume=1&take_over=1: an older tab taking the participant back (docs/api.md, "Waits and tabs").
bool flag_query(const Request& r, const std::string& name) {
  const auto it = r.query.find(name);
  if (it == r.query.end()) return false;
  if (it->second == "1") return true;
  throw InvalidInput(name + ": '" + brief(it->second) + "' is not 1");
}

// The Tava-Tab header of an answer: the tab id the page got from its enrolment or GET /api/state?resume=1.
Tab tab_of(const Request& r) {
  if (r.tab.empty()) return {};
  const bool ok = r.tab.size() <= 64 && std::all_of(r.tab.begin(), r.tab.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) != 0;
                  });
  if (!ok) throw InvalidInput("Tava-Tab: '" + brief(r.tab) + "' is not a tab id (1 to 64 letters and digits)");
  return {r.tab};
}

// The stated weights of a mission start: "preference" {objective id: weight} with every objective of the task
// once, each in [0, 1], summing to 1 (±1e-6); or, for a task of 2 objectives only, "preference_health" (the first
// objective's weight w, the second's 1 − w). In the task's objective order.
std::vector<double> preference_of(JsonObject& b, const study::Task& task) {
  const int m = task.num_objectives();
  const Json* given = b.get("preference", false);
  const auto first = m == 2 ? b.optional_number("preference_health", 0.0, 1.0) : std::nullopt;
  if (m != 2 && b.has("preference_health")) {
    b.get("preference_health", false);
    throw InvalidInput("preference_health: only for a task of 2 objectives; this study has " + std::to_string(m) +
                       ": send \"preference\": {objective id: weight} instead");
  }
  if (given != nullptr && first) throw InvalidInput("preference_health: give either it or preference, not both");
  if (first) return {*first, 1.0 - *first};
  std::string ids;
  for (const auto& o : task.objectives) ids += (ids.empty() ? "" : ", ") + o.id;
  if (given == nullptr) {
    throw InvalidInput("preference: required, an object {objective id: weight} with every objective (" + ids +
                       ") once, weights in [0, 1] summing to 1");
  }
  if (!given->is_object()) {
    throw InvalidInput("preference: " + brief(*given) + " is not an object {objective id: weight} of " + ids);
  }
  for (const auto& [key, v] : given->items()) {
    if (std::none_of(task.objectives.begin(), task.objectives.end(), [&k = key](const auto& o) { return o.id == k; }))
      throw InvalidInput("preference." + brief(key) + ": not an objective of this study (" + ids + ")");
  }
  std::vector<double> w;
  double sum = 0.0;
  for (const auto& o : task.objectives) {
    if (!given->contains(o.id)) throw InvalidInput("preference." + o.id + ": required (every objective: " + ids + ")");
    w.push_back(study::json_number("preference." + o.id, given->at(o.id), 0.0, 1.0));
    sum += w.back();
  }
  if (std::abs(sum - 1.0) > 1e-6) {
    throw InvalidInput("preference: the weights sum to " + format_value(sum) + ", must sum to 1 (±1e-6)");
  }
  return w;
}

// An agent outcome's "action": the action's index 0..n−1 or its id (a string).
int action_of(JsonObject& b, const Scenario& scenario) {
  const int n = scenario.num_actions();
  const Json& v = b.raw("action", true);
  if (!v.is_string()) return study::json_integer("action", v, 0, n - 1);
  const auto& ids = scenario.actions();
  const std::string id = v.get<std::string>();
  for (int a = 0; a < n; ++a) {
    if (ids[static_cast<std::size_t>(a)] == id) return a;
  }
  std::string names;
  for (const auto& x : ids) names += (names.empty() ? "" : ", ") + x;
  throw InvalidInput("action: '" + brief(id) + "' is not an action of this study (" + names + ", or 0 to " +
                     std::to_string(n - 1) + ")");
}

}  // namespace

std::string bearer_token(const Request& request, bool query_allowed) {
  const std::string prefix = "Bearer ";
  if (request.authorization.rfind(prefix, 0) == 0) return request.authorization.substr(prefix.size());
  if (query_allowed) {
    if (auto it = request.query.find("token"); it != request.query.end()) return it->second;
  }
  return "";
}

std::string session_cookie(const Request& request) {
  std::string_view header = request.cookie;
  while (!header.empty()) {
    const auto semi = header.find(';');
    std::string_view pair = header.substr(0, semi);
    while (!pair.empty() && pair.front() == ' ') pair.remove_prefix(1);
    const auto eq = pair.find('=');
    if (eq != std::string_view::npos && pair.substr(0, eq) == kSessionCookie) {
      const std::string_view v = pair.substr(eq + 1);
      if (v.empty() || v.size() > 128) return "";
      return std::string(v);
    }
    if (semi == std::string_view::npos) break;
    header.remove_prefix(semi + 1);
  }
  return "";
}

namespace {

// Set-Cookie of a new session: HttpOnly (no script reads it), SameSite=Strict (no other site's page sends it),
// Secure when the request came over HTTPS, ending with the session.
std::string set_session_cookie(const NewSession& s, bool secure) {
  const auto max_age = std::chrono::duration_cast<std::chrono::seconds>(Accounts::kSessionLifetime).count();
  return std::string(kSessionCookie) + "=" + s.cookie + "; Path=/; Max-Age=" + std::to_string(max_age) +
         "; HttpOnly; SameSite=Strict" + (secure ? "; Secure" : "");
}

std::string clear_session_cookie(bool secure) {
  return std::string(kSessionCookie) + "=; Path=/; Max-Age=0; HttpOnly; SameSite=Strict" + (secure ? "; Secure" : "");
}

bool is_read(const std::string& method) {
  return method == "GET" || method == "HEAD";
}

const AdminRoute* admin_route(const std::string& method, const std::vector<std::string>& path, bool& path_known) {
  std::vector<std::string> params;
  path_known = false;
  for (const auto& r : kAdminRoutes) {
    if (!match(segments(std::string(r.pattern)), path, params)) continue;
    path_known = true;
    if (r.method == method) return &r;
  }
  return nullptr;
}

}  // namespace

Response Api::error_response(std::exception_ptr e) {
  try {
    std::rethrow_exception(e);
  } catch (const ServiceError& x) {
    Response r = error(x.code(), x.what());
    if (x.code() == ErrorCode::rate_limited || x.retry_after_s() > 0)
      r.headers["Retry-After"] = std::to_string(std::max(1, x.retry_after_s()));
    if (x.code() == ErrorCode::too_early) {
      Json body = Json::parse(r.body);
      body["ms_left"] = x.ms_left();
      r.body = body.dump();
    }
    return r;
  } catch (const InvalidInput& x) {
    return error(ErrorCode::invalid_input, x.what());
  } catch (const StateError& x) {
    return error(ErrorCode::out_of_order, x.what());
  } catch (const store::StoreError& x) {
    return error(ErrorCode::store_unavailable, std::string("the answer was not stored: ") + x.what());
  } catch (const Json::exception& x) {
    return error(ErrorCode::internal, std::string("internal error: ") + x.what());
  } catch (const std::exception& x) {
    return error(ErrorCode::internal, std::string("internal error: ") + x.what());
  } catch (...) {
    return error(ErrorCode::internal, "internal error");
  }
}

Response Api::status_response(int status) {
  switch (status) {
    case 400:
      return error(ErrorCode::invalid_input, "the request is not valid HTTP");
    case 404:
      return error(ErrorCode::not_found, "no such page");
    case 405:
      return error(ErrorCode::method_not_allowed, "method not allowed");
    case 408:
      return error(ErrorCode::timeout, "the request did not arrive in time; the connection is closed");
    case 415:
      return error(ErrorCode::unsupported_media_type, "a request body must be JSON (Content-Type: application/json)");
    case 413:
      return error(ErrorCode::too_large, "the request body is larger than the server accepts");
    case 414:
      return error(ErrorCode::too_large, "the request line is longer than the server accepts", 414);
    case 431:
      return error(ErrorCode::too_large, "the request headers are larger than the server accepts", 431);
    case 503:
      return error(ErrorCode::busy,
                   "the server has too many open connections (from your address, or in all); try again shortly");
    default:
      return error(status >= 500 ? ErrorCode::internal : ErrorCode::invalid_input, "HTTP " + std::to_string(status),
                   status);
  }
}

Api::Api(Studies& studies, ApiLimits limits)
    : studies_(studies), limits_(limits), admin_guard_(limits.admin_free_tries) {
  admin_guard_.log = [](const std::string& line) { std::cerr << "tava serve: " + line + "\n" << std::flush; };
}

Api::Admission Api::admit(const Request& request, Access access) const {
  Admission out;
  if (const int wait = admin_guard_.locked_for(request.client)) {
    out.refusal = error(ErrorCode::rate_limited,
                        "admin: too many wrong admin credentials or logins from your "
                        "address; try again in " +
                            std::to_string(wait) + " s");
    out.refusal->headers["Retry-After"] = std::to_string(wait);
    return out;
  }
  if (access == Access::open) return out;
  const std::string bearer = bearer_token(request, false), cookie = session_cookie(request);
  out.credential = !bearer.empty() || !cookie.empty();
  try {
    if (!bearer.empty()) {
      if (!tokens_equal(bearer, studies_.admin_token()))
        throw ServiceError(ErrorCode::unauthorized, "Authorization: not the admin token");
      out.principal = Principal{"admin-token", Role::owner, std::nullopt, false, ""};
    } else if (!cookie.empty()) {
      out.principal = studies_.accounts().session(cookie, wall_clock_ms());
      if (!out.principal) {
        throw ServiceError(ErrorCode::unauthorized,
                           "admin: the session has ended (expired, logged out or unknown); log in again");
      }
      if (!is_read(request.method) && !tokens_equal(request.csrf, Accounts::csrf_of(cookie))) {
        throw ServiceError(ErrorCode::forbidden,
                           std::string("X-CSRF-Token: ") + (request.csrf.empty() ? "missing" : "not this session's") +
                               "; a write of a session needs the csrf of its login (or of GET /api/admin/session)");
      }
    } else {
      throw ServiceError(ErrorCode::unauthorized,
                         "admin: log in (POST /api/admin/login) or send Authorization: Bearer <admin token>");
    }
    const Principal& p = *out.principal;
    if (p.must_change && access != Access::signed_in) {
      throw ServiceError(ErrorCode::forbidden, "account '" + p.actor +
                                                   "': set a new password first (POST /api/admin/password); the "
                                                   "one-time password opens nothing else");
    }
    if (!allows(p.role, access)) {
      throw ServiceError(ErrorCode::forbidden, request.method + " " + brief(request.path, 200) + ": needs the role " +
                                                   std::string(to_string(access)) + "; '" + p.actor + "' is a " +
                                                   std::string(to_string(p.role)));
    }
  } catch (...) {
    out.refusal = error_response(std::current_exception());
  }
  return out;
}

void Api::audit(const Request& request, const AdminRoute& route, const std::string& actor, int status) const {
  if (is_read(request.method)) return;
  store::AuditRecord r;
  r.actor = actor.substr(0, 64), r.client = request.client;
  r.action = request.method + " " + brief(request.path, 300);
  if (const auto study = study_query(request)) r.action += "?study=" + brief(*study, 200);
  r.detail = route.audit_body ? request.body.substr(0, 2000) : "";
  r.status = status;
  try {
    studies_.accounts().append_audit(r);
  } catch (const std::exception& e) {
    std::cerr << "tava serve: the audit log could not be written (" << e.what() << "): " << r.actor << " " << r.action
              << " " << r.status << "\n"
              << std::flush;
  }
}

std::optional<Response> Api::authorize_admin(const Request& request, Service** study) const {
  bool known = false;
  const AdminRoute* route = admin_route(request.method, segments(request.path), known);
  if (route == nullptr) return status_response(404);
  Admission a = admit(request, route->access);
  if (a.refusal && a.refusal->status == 401 && a.credential) admin_guard_.failed(request.client);
  if (a.refusal) return a.refusal;
  admin_guard_.succeeded(request.client);
  if (study != nullptr) {
    try {
      *study = &studies_.choose(study_query(request));
    } catch (...) {
      return error_response(std::current_exception());
    }
  }
  return std::nullopt;
}

Response Api::admin_link(const Request& request) const {
  Response out;
  out.status = 303;
  out.content_type = "text/plain; charset=utf-8";
  out.headers["Cache-Control"] = "no-store";
  if (admin_guard_.locked_for(request.client) > 0) {
    out.headers["Location"] = "/admin#locked";
    return out;
  }
  const auto it = request.query.find("login");
  if (it == request.query.end() || !studies_.accounts().consume_login_link(it->second)) {
    admin_guard_.failed(request.client);
    out.headers["Location"] = "/admin#refused";
    return out;
  }
  admin_guard_.succeeded(request.client);
  const NewSession s = studies_.accounts().owner_session("login-link");
  out.headers["Location"] = "/admin";
  out.headers["Set-Cookie"] = set_session_cookie(s, request.secure);
  static const AdminRoute link{"GET", "/admin?login", Access::open, false};
  Request logged = request;
  logged.method = "LOGIN", logged.path = "/admin?login=…";
  audit(logged, link, "login-link", 303);
  return out;
}

namespace {

// The service checks numbers against the study; these bound the parse.
constexpr int missions = 1000, sites = 10000;

std::string participant_token(const Request& q) {
  return bearer_token(q, false);
}
// Who calls an admin route (Api::handle set it: every admin route's handler runs after admission).
const Principal& caller(const Request& q) {
  if (!q.principal) throw ServiceError(ErrorCode::unauthorized, "admin: not signed in");
  return *q.principal;
}

Response session_response(const NewSession& s, bool secure, int status = 200) {
  Response out = json_response(encode(s), status);
  out.headers["Set-Cookie"] = set_session_cookie(s, secure);
  return out;
}

// The routes: built once; a call gets the service, the request and the path's parameters.
const std::vector<Route>& routes() {
  static const std::vector<Route> table{
      {Endpoint::enroll,
       [](Service& s, const Request& q, const Params& p) {
         JsonObject b = body(q);
         EnrollInput in;
         const Json& rec = b.raw("recruitment", false);
         if (!rec.is_null()) {
           if (!rec.is_object()) throw InvalidInput("recruitment: must be an object of recruitment ids");
           JsonObject ids(rec, "recruitment");
           for (const auto& k : kRecruitmentKeys) {
             const std::string key(k.name);
             if (ids.has(key)) in.recruitment[key] = ids.string(key, 128);
           }
           ids.finish();
         }
         // "pilot": the code of a pilot link (…?pilot=<code>, made on the admin page); false is no pilot.
         const Json& pilot = b.raw("pilot", false);
         if (pilot.is_boolean() && pilot.get<bool>()) {
           throw InvalidInput(
               "pilot: true is not accepted; pilot participants enrol through a pilot link of the admin "
               "page (/s/<study>?pilot=<code>), whose code goes here");
         }
         if (pilot.is_string())
           in.pilot_code = study::json_string("pilot", pilot, 128);
         else if (!pilot.is_null() && !pilot.is_boolean())
           throw InvalidInput("pilot: must be the code of a pilot link (a string)");
         // "source": "loadtest" marks tava loadtest's participants; only with an admin credential of a researcher
         // or owner (Api::handle admits such an enrolment as it admits an admin write).
         if (b.has("source")) {
           const std::string source = b.string("source", 16);
           if (source != "human" && source != "loadtest")
             throw InvalidInput("source: '" + source + "' is not human or loadtest");
           if (source == "loadtest") {
             if (!q.principal)
               throw ServiceError(ErrorCode::unauthorized,
                                  "source: loadtest needs an admin credential (Authorization: Bearer <admin token>)");
             in.source = source;
           }
         }
         b.finish();
         // The browser's stored token, if any: resumes its participant (a load-test enrolment's is the admin's).
         if (in.source != "loadtest") in.token = participant_token(q);
         in.client = q.client;
         return json_response(s.enroll(p[0], in));
       }},
      {Endpoint::state,
       [](Service& s, const Request& q, const Params&) {
         const bool take_over = flag_query(q, "take_over");
         if (take_over && !flag_query(q, "resume")) throw InvalidInput("take_over: only with resume=1");
         return json_response(s.participants().state(participant_token(q), flag_query(q, "resume"), take_over));
       }},
      {Endpoint::events,
       [](Service& s, const Request& q, const Params&) {
         const std::string token = participant_token(q);
         return json_response(
             s.participants().events(token, decode_client_events(study::parse_strict_object(q.body, -1))));
       }},
      {Endpoint::consent,
       [](Service& s, const Request& q, const Params&) {
         JsonObject b = body(q);
         const bool accept = b.boolean("accept");
         b.finish();
         return json_response(s.participants().consent(participant_token(q), accept, tab_of(q)));
       }},
      {Endpoint::demographics,
       [](Service& s, const Request& q, const Params&) {
         const JsonObject b = body(q);
         return json_response(
             s.participants().answer(participant_token(q), Answer::demographics, 0, b.doc(), tab_of(q)));
       }},
      {Endpoint::instructions,
       [](Service& s, const Request& q, const Params&) {
         JsonObject b = body(q);
         const Json& c = b.raw("comprehension", true);
         if (!c.is_object()) throw InvalidInput("comprehension: must be an object {question id: chosen option}");
         std::map<std::string, std::string> answers;
         for (const auto& [id, v] : c.items()) answers[id] = study::json_string("comprehension." + brief(id), v, 1000);
         b.finish();
         return json_response(s.participants().instructions(participant_token(q), answers, tab_of(q)));
       }},
      {Endpoint::mission_start,
       [](Service& s, const Request& q, const Params& p) {
         const int m = path_integer("mission", p[0], 1, missions);
         JsonObject b = body(q);
         MissionStartInput in;
         in.preference = preference_of(b, s.experiment().study().task());
         in.initial_trust = b.number("initial_trust", 0.0, 1.0);
         if (const Json* answers = b.get("questionnaires", false)) in.questionnaires = *answers;
         b.finish();
         return json_response(s.participants().start_mission(participant_token(q), m, in, tab_of(q)));
       }},
      {Endpoint::site,
       [](Service& s, const Request& q, const Params& p) {
         return json_response(s.participants().site(participant_token(q), path_integer("mission", p[0], 1, missions),
                                                    path_integer("site", p[1], 1, sites)));
       }},
      {Endpoint::choice,
       [](Service& s, const Request& q, const Params& p) {
         const int m = path_integer("mission", p[0], 1, missions), i = path_integer("site", p[1], 1, sites);
         JsonObject b = body(q);
         ChoiceInput in;
         in.action = b.integer("action", 0, s.experiment().scenario()->num_actions() - 1);
         in.decision_ms = b.optional_number("decision_ms", 0.0, 1e9);
         b.finish();
         return json_response(s.participants().choice(participant_token(q), m, i, in, tab_of(q)));
       }},
      {Endpoint::trust,
       [](Service& s, const Request& q, const Params& p) {
         const int m = path_integer("mission", p[0], 1, missions), i = path_integer("site", p[1], 1, sites);
         JsonObject b = body(q);
         const double report = b.number("trust_report", 0.0, 1.0);
         b.finish();
         return json_response(s.participants().trust(participant_token(q), m, i, report, tab_of(q)));
       }},
      {Endpoint::questionnaire,
       [](Service& s, const Request& q, const Params& p) {
         const int m = path_integer("mission", p[0], 1, missions);
         const JsonObject b = body(q);
         return json_response(s.participants().questionnaire(participant_token(q), m, b.doc(), tab_of(q)));
       }},
      {Endpoint::complete,
       [](Service& s, const Request& q, const Params&) {
         const JsonObject b = body(q);
         return json_response(s.participants().complete(participant_token(q), b.doc(), tab_of(q)));
       }},
      {"GET", "/api/admin/participants",
       [](Service& s, const Request&, const Params&) { return json_response(s.admin().participants()); }},
      {"GET", "/api/admin/participants/:id/trust",
       [](Service& s, const Request&, const Params& p) { return json_response(s.admin().trust(p[0])); }},
      {"POST", "/api/admin/participants/:id/exclude",
       [](Service& s, const Request& q, const Params& p) {
         JsonObject b = body(q);
         const bool excluded = b.boolean("excluded");
         b.finish();
         return json_response(s.admin().exclude(p[0], excluded));
       }},
      {"POST", "/api/admin/participants/:id/restore",
       [](Service& s, const Request& q, const Params& p) {
         body(q).finish();
         return json_response(s.admin().restore(p[0]));
       }},
      // The whole study as one zip (package.hpp): ?pilot=1 the pilot participants, ?excluded=1 with the excluded;
      // built into a temporary file, one build at a time (503 with Retry-After during another), sent in pieces.
      {"GET", "/api/admin/export/package.zip",
       [](Service& s, const Request& q, const Params&) {
         PackageOptions options;
         options.pilot = pilot_query(q), options.excluded = flag_query(q, "excluded");
         options.loadtest = loadtest_query(q);
         const PackageBuild build = try_package_build();
         if (!build.owns_lock())
           throw ServiceError(
               ErrorCode::busy,
               "another study package is being built; try again in " + std::to_string(kPackageRetryAfterS) + " s",
               kPackageRetryAfterS);
         Response out;
         out.stream = zip_stream(s.admin().package(options), std::time(nullptr));
         out.content_type = "application/zip";
         out.headers["Content-Disposition"] =
             "attachment; filename=\"" + std::string(options.pilot ? "pilot-" : "") + s.study_id() + "-package.zip\"";
         out.headers["Cache-Control"] = "no-store";
         return out;
       }},
      {"GET", "/api/admin/export/:file",
       [](Service& s, const Request& q, const Params& p) {
         const bool pilot = pilot_query(q);
         Response out;
         out.stream = s.admin().export_stream(p[0], pilot, loadtest_query(q));
         out.content_type = "text/csv; charset=utf-8";
         out.headers["Content-Disposition"] =
             "attachment; filename=\"" + std::string(pilot ? "pilot-" : "") + p[0] + "\"";
         out.headers["Cache-Control"] = "no-store";
         return out;
       }},
      {"GET", "/api/admin/report",
       [](Service& s, const Request& q, const Params&) {
         Response out;
         out.body = s.admin().report(pilot_query(q), loadtest_query(q));
         out.content_type = "text/html; charset=utf-8";
         out.headers["Cache-Control"] = "no-store";
         return out;
       }},
      {"GET", "/api/admin/agent-keys",
       [](Service& s, const Request&, const Params&) { return json_response(s.admin().credentials("agent_key")); }},
      {"POST", "/api/admin/agent-keys",
       [](Service& s, const Request& q, const Params&) {
         JsonObject b = body(q);
         CredentialInput in;
         in.label = b.string("label", 100);
         in.max_agents = b.optional_integer("max_agents", 1, 1000000);
         in.max_sites = b.optional_integer("max_sites", 1, sites);
         b.finish();
         return json_response(s.admin().create_credential("agent_key", in), 201);
       }},
      {"POST", "/api/admin/agent-keys/:id/revoke",
       [](Service& s, const Request& q, const Params& p) {
         JsonObject b = body(q);
         b.finish();
         return json_response(s.admin().revoke_credential("agent_key", p[0]));
       }},
      {"GET", "/api/admin/pilot-links",
       [](Service& s, const Request&, const Params&) { return json_response(s.admin().credentials("pilot_link")); }},
      {"POST", "/api/admin/pilot-links",
       [](Service& s, const Request& q, const Params&) {
         JsonObject b = body(q);
         CredentialInput in;
         in.label = b.string("label", 100);
         b.finish();
         return json_response(s.admin().create_credential("pilot_link", in), 201);
       }},
      {"POST", "/api/admin/pilot-links/:id/revoke",
       [](Service& s, const Request& q, const Params& p) {
         JsonObject b = body(q);
         b.finish();
         return json_response(s.admin().revoke_credential("pilot_link", p[0]));
       }},
      {"POST", "/api/agent/sessions",
       [](Service& s, const Request& q, const Params&) {
         const AgentKey key =
             s.credentials().authorize_agent_key(participant_token(q));  // 401 before anything else is looked at
         JsonObject b = body(q);
         AgentCreateInput in;
         in.study = b.string("study", 200);
         in.strategy = b.string("strategy", 100);
         in.participant = b.string("participant", 200);
         in.initial_trust = b.number("initial_trust", 0.0, 1.0);
         in.sites = b.optional_integer("sites", 1, sites);
         const Json& threats = b.raw("prior_threats", false);
         if (!threats.is_null()) {
           if (!threats.is_array() || threats.empty() || threats.size() > static_cast<std::size_t>(sites)) {
             throw InvalidInput("prior_threats: must be a list of 1 to " + std::to_string(sites) +
                                " numbers in [0, 1]");
           }
           std::vector<double> d;
           for (std::size_t k = 0; k < threats.size(); ++k)
             d.push_back(study::json_number("prior_threats[" + std::to_string(k + 1) + "]", threats[k], 0.0, 1.0));
           in.prior_threats = d;
         }
         in.robot_health_weight = b.optional_number("robot_health_weight", 0.0, 1.0);
         const Json& weights = b.raw("robot_weights", false);
         if (!weights.is_null()) {
           const int m = s.experiment().scenario()->num_objectives();
           if (!weights.is_array() || static_cast<int>(weights.size()) != m) {
             throw InvalidInput("robot_weights: must be a list of " + std::to_string(m) +
                                " numbers in [0, 1] summing to 1 (one per objective, in the task's order)");
           }
           std::vector<double> w;
           for (std::size_t k = 0; k < weights.size(); ++k)
             w.push_back(study::json_number("robot_weights[" + std::to_string(k + 1) + "]", weights[k], 0.0, 1.0));
           in.robot_weights = w;
         }
         b.finish();
         return json_response(s.agents().create(key, in), 201);
       }},
      {"POST", "/api/agent/sessions/:id/recommend",
       [](Service& s, const Request& q, const Params& p) {
         JsonObject b = body(q);
         RecommendInput in;
         in.site = b.integer("site", 1, sites);
         in.after_scan = b.number("after_scan", 0.0, 1.0);
         b.finish();
         return json_response(s.agents().recommend(p[0], participant_token(q), in));
       }},
      {"POST", "/api/agent/sessions/:id/outcome",
       [](Service& s, const Request& q, const Params& p) {
         JsonObject b = body(q);
         OutcomeInput in;
         in.site = b.integer("site", 1, sites);
         in.action = action_of(b, *s.experiment().scenario());
         in.threat = b.integer("threat", 0, 1);
         in.trust_report = b.number("trust_report", 0.0, 1.0);
         b.finish();
         return json_response(s.agents().outcome(p[0], participant_token(q), in));
       }},
      {"GET", "/api/agent/sessions/:id",
       [](Service& s, const Request& q, const Params& p) {
         return json_response(s.agents().state(p[0], participant_token(q)));
       }},
  };
  return table;
}

// A study's state and version as the admin page lists them.
Json study_json(Service& s) {
  return {{"name", s.study_id()},
          {"state", std::string(to_string(s.state()))},
          {"version", s.version()},
          {"missions", s.experiment().study().missions()},
          {"sites", s.experiment().study().sites},
          {"link", "/s/" + s.study_id()}};
}

const std::vector<StudiesRoute>& studies_routes() {
  static const std::vector<StudiesRoute> table{
      // The health check: the study of ?study=<name> (else the first served) and every study's name.
      {"GET", segments(std::string(info(Endpoint::health).pattern)),
       [](Studies& all, const Request& q, const Params&) {
         const auto it = q.query.find("study");
         Service& s = it == q.query.end() ? all.first() : all.choose(it->second);
         Json names = Json::array();
         for (Service* x : all.all()) names.push_back(x->study_id());
         return json_response(
             {{"ok", true}, {"study", s.study_id()}, {"studies", names}, {"devices", study::to_string(s.devices())}});
       }},
      // Admin sign-in (docs/api.md, "Admin accounts"); who may call which admin route: admin_routes.hpp.
      {"POST", segments("/api/admin/login"),
       [](Studies& all, const Request& q, const Params&) {
         JsonObject b = body(q);
         const std::string name = b.string("name", 200), password = b.string("password", Accounts::kMaxPassword);
         b.finish();
         return session_response(all.accounts().login(name, password), q.secure);
       }},
      {"POST", segments("/api/admin/logout"),
       [](Studies& all, const Request& q, const Params&) {
         JsonObject b = body(q);
         b.finish();
         if (!caller(q).cookie.empty()) all.accounts().logout(caller(q).cookie);
         Response out = json_response({{"ok", true}});
         out.headers["Set-Cookie"] = clear_session_cookie(q.secure);
         return out;
       }},
      {"GET", segments("/api/admin/session"),
       [](Studies&, const Request& q, const Params&) { return json_response(encode(caller(q))); }},
      {"POST", segments("/api/admin/password"),
       [](Studies& all, const Request& q, const Params&) {
         JsonObject b = body(q);
         const std::string current = b.string("password", Accounts::kMaxPassword);
         const std::string next = b.string("new_password", 100000);
         b.finish();
         return session_response(all.accounts().change_password(caller(q), current, next), q.secure);
       }},
      {"GET", segments("/api/admin/accounts"),
       [](Studies& all, const Request&, const Params&) { return json_response(encode(all.accounts().list())); }},
      {"POST", segments("/api/admin/accounts"),
       [](Studies& all, const Request& q, const Params&) {
         JsonObject b = body(q);
         const std::string name = b.string("name", 200);
         const Role role = parse_role("role", b.string("role", 20));
         b.finish();
         const std::string password = all.accounts().add(name, role);
         return json_response(Json{{"name", name}, {"role", to_string(role)}, {"password", password}}, 201);
       }},
      {"POST", segments("/api/admin/accounts/:name/reset"),
       [](Studies& all, const Request& q, const Params& p) {
         JsonObject b = body(q);
         b.finish();
         return json_response(Json{{"name", p[0]}, {"password", all.accounts().reset(p[0])}});
       }},
      {"POST", segments("/api/admin/accounts/:name/remove"),
       [](Studies& all, const Request& q, const Params& p) {
         JsonObject b = body(q);
         b.finish();
         if (caller(q).account == p[0]) throw InvalidInput("account '" + p[0] + "': an account cannot remove itself");
         all.accounts().remove(p[0]);
         return json_response(Json{{"name", p[0]}, {"removed", true}});
       }},
      // A one-time login link (scripts and tests opening the dashboard; tava serve prints the first one).
      {"POST", segments("/api/admin/login-link"),
       [](Studies& all, const Request& q, const Params&) {
         JsonObject b = body(q);
         b.finish();
         const auto minutes = std::chrono::duration_cast<std::chrono::seconds>(Accounts::kLoginLinkLifetime).count();
         return json_response(
             Json{{"path", "/admin?login=" + all.accounts().make_login_link()}, {"expires_in_s", minutes}}, 201);
       }},
      {"GET", segments("/api/admin/audit"),
       [](Studies& all, const Request& q, const Params&) {
         std::int64_t after = 0;
         int limit = 1000;
         if (const auto it = q.query.find("after"); it != q.query.end())
           after = path_integer("after", it->second, 0, 999999999);
         if (const auto it = q.query.find("limit"); it != q.query.end())
           limit = path_integer("limit", it->second, 1, 10000);
         return json_response(encode(all.accounts().audit(after, limit)));
       }},
      {"GET", segments("/api/admin/studies"),
       [](Studies& all, const Request&, const Params&) {
         Json list = Json::array();
         for (Service* s : all.all()) list.push_back(study_json(*s));
         return json_response({{"studies", list}});
       }},
      // A study file uploaded as {"toml": "<the file's text>"}: a new study (a draft) or the next version of a
      // served one's texts.
      {"POST", segments("/api/admin/studies"),
       [](Studies& all, const Request& q, const Params&) {
         JsonObject b = body(q);
         const Json& toml = b.raw("toml", true);
         if (!toml.is_string() || toml.get<std::string>().empty())
           throw InvalidInput("toml: must be a study file's text (a string)");
         const std::string text = toml.get<std::string>();
         b.finish();
         bool added = false;
         Service& s = all.add(study::parse_study(text, "toml"), Origin::admin, &added);
         return json_response(study_json(s), added ? 201 : 200);
       }},
      {"POST", segments("/api/admin/studies/:name/state"),
       [](Studies& all, const Request& q, const Params& p) {
         Service& s = all.choose(p[0]);
         JsonObject b = body(q);
         const Lifecycle state = lifecycle_from_string("state", b.string("state", 20));
         b.finish();
         s.set_state(state);
         return json_response(study_json(s));
       }},
  };
  return table;
}

}  // namespace

std::vector<std::string> Api::route_names() {
  std::vector<std::string> out;
  const auto add = [&out](const std::string& method, const std::vector<std::string>& parts) {
    std::string pattern;
    for (const auto& part : parts) pattern += "/" + part;
    out.push_back(method + " " + pattern);
  };
  for (const auto& r : studies_routes()) add(r.method, r.parts);
  for (const auto& r : routes()) add(r.method, r.parts);
  return out;
}

std::optional<std::string> study_query(const Request& request) {
  const auto it = request.query.find("study");
  if (it == request.query.end()) return std::nullopt;
  return it->second;
}

Service& Api::study_of(const Request& r, int scope, const std::vector<std::string>& params) const {
  switch (static_cast<Scope>(scope)) {
    case Scope::path_study:
      if (Service* s = studies_.find(params.at(0))) return *s;
      throw ServiceError(ErrorCode::not_found, "study '" + brief(params.at(0)) + "': not served here");
    case Scope::participant:
      return studies_.by_participant_token(participant_token(r));
    case Scope::admin:
      // Admitted already (Api::handle): a stranger learns no study names.
      return studies_.choose(study_query(r));
    case Scope::agent_key: {
      // The study the body names (its check, and the key's, are the route's).
      const Json doc = Json::parse(r.body, nullptr, false);
      if (doc.is_object() && doc.contains("study") && doc["study"].is_string()) {
        if (Service* s = studies_.find(doc["study"].get<std::string>())) return *s;
      }
      return studies_.first();
    }
    case Scope::agent_id:
      return studies_.by_agent(params.at(0));
  }
  return studies_.first();
}

// An enrolment as source = "loadtest": it carries an admin credential, so it is admitted like an admin write.
static bool loadtest_enrolment(const Request& r, int max_depth) {
  const std::string end = "/enroll";
  if (r.method != "POST" || r.path.rfind("/api/studies/", 0) != 0 || r.path.size() < end.size() ||
      r.path.compare(r.path.size() - end.size(), end.size(), end) != 0)
    return false;
  try {
    study::check_json_bytes(r.body, max_depth);
    const Json b = Json::parse(r.body, nullptr, false);
    return b.is_object() && b.contains("source") && b["source"] == "loadtest";
  } catch (const std::exception&) {
    return false;
  }
}

Response Api::handle(const Request& r) const {
  // Every admin route: its row of admin_routes.hpp, then admission (credential, CSRF, role), then the handler;
  // a write, admitted or refused after its caller was known, goes to the audit log. A load-test enrolment is
  // admitted as a researcher's write.
  static const AdminRoute loadtest{"POST", "/api/studies/:study/enroll", Access::researcher};
  const bool admin_path = r.path.rfind("/api/admin/", 0) == 0;
  if (!admin_path && !loadtest_enrolment(r, limits_.max_json_depth)) return dispatch(r);
  bool known = false;
  const AdminRoute* route = admin_path ? admin_route(r.method, segments(r.path), known) : &loadtest;
  if (route == nullptr) {
    if (known)
      return error(ErrorCode::method_not_allowed, r.method + " " + brief(r.path, 200) + ": method not allowed");
    return error(ErrorCode::not_found, brief(r.path, 200) + ": no such endpoint (see docs/api.md)");
  }
  Admission a = admit(r, route->access);
  Response out;
  std::string actor = a.principal ? a.principal->actor : "";
  if (a.refusal) {
    out = std::move(*a.refusal);
  } else {
    Request admitted = r;
    admitted.principal = a.principal;
    out = dispatch(admitted);
  }
  const bool login = route->access == Access::open;
  if (login && r.method == "POST") {
    try {
      actor = Json::parse(r.body).value("name", std::string("?"));
    } catch (...) {
      actor = "?";
    }
  }
  if (out.status == 401 && (a.credential || login)) admin_guard_.failed(r.client);
  if (out.status < 400) admin_guard_.succeeded(r.client);
  if (admin_path && !actor.empty() && out.status != 429) audit(r, *route, actor, out.status);
  return out;
}

Response Api::dispatch(const Request& r) const {
  try {
    if (!r.body.empty() && !is_json_media_type(r.content_type)) {
      return error(ErrorCode::unsupported_media_type,
                   "Content-Type: '" + brief(r.content_type) + "' is not application/json");
    }
    study::check_json_bytes(r.body, limits_.max_json_depth);
    const auto path = segments(r.path);
    std::vector<std::string> params;
    bool path_known = false;
    for (const auto& route : studies_routes()) {
      if (!match(route.parts, path, params)) continue;
      path_known = true;
      if (route.method == r.method) return route.call(studies_, r, params);
    }
    for (const auto& route : routes()) {
      if (!match(route.parts, path, params)) continue;
      path_known = true;
      if (route.method != r.method) continue;
      Service& s = study_of(r, static_cast<int>(route.scope), params);
      if (route.scope == Scope::participant && r.method == "POST") s.require_writable();
      return route.call(s, r, params);
    }
    if (path_known)
      return error(ErrorCode::method_not_allowed, r.method + " " + brief(r.path, 200) + ": method not allowed");
    return error(ErrorCode::not_found, brief(r.path, 200) + ": no such endpoint (see docs/api.md)");
  } catch (...) {
    return error_response(std::current_exception());
  }
}

}  // namespace tava::server

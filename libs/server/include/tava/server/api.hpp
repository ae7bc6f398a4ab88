// The api layer: HTTP-shaped values in and out, no HTTP library. Decodes a request (path parameters, JSON
// body: types, ranges, unknown keys), calls the service, encodes the answer. Every error becomes a response
// here, in one place (`error_response`): 400 invalid_input, 401 unauthorized, 403 forbidden / limit_reached,
// 404 not_found, 405 method_not_allowed, 409 out_of_order / already_completed / already_enrolled /
// too_early (with ms_left) / other_tab,
// 422 unavailable, 429 rate_limited (with Retry-After), 503 store_unavailable / study_full, 500 internal; the
// body is {"error": "<what was wrong>", "code": "<id>"}.
#pragma once

#include <exception>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "tava/server/accounts.hpp"
#include "tava/server/admin_routes.hpp"
#include "tava/server/protect.hpp"
#include "tava/server/service.hpp"
#include "tava/study/json_input.hpp"

namespace tava::server {

struct Request {
  std::string method;  // "GET", "POST"
  std::string path;    // without the query string
  std::map<std::string, std::string> query;
  std::string authorization;  // the Authorization header, as sent
  std::string content_type;   // the Content-Type header, as sent
  std::string cookie;         // the Cookie header, as sent (the admin session: tava_admin=…)
  bool secure = false;        // reached over HTTPS (tava serve's own, or a trusted proxy's X-Forwarded-Proto)
  std::string client;         // the client's address (IP, as text): per-client limits, recorded addresses
  std::string tab;            // the Tava-Tab header, as sent (the page load an answer comes from)
  std::string csrf;           // the X-CSRF-Token header, as sent (a session's admin writes)
  std::string body;
  std::optional<Principal> principal;  // set by Api::handle for an admitted admin route: who calls it
};

struct Response {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::map<std::string, std::string> headers;
  // When set, the body instead: produced and sent piece by piece (Admin::export_stream), on service threads.
  std::function<bool(std::string& out)> stream;
};

struct ApiLimits {
  int max_json_depth = 32;   // nesting of arrays and objects in a body (400 beyond, checked before parsing)
  int admin_free_tries = 5;  // AdminGuard: wrong admin credentials or logins from one address before the lock-outs
};

class Api {
 public:
  explicit Api(Studies& studies, ApiLimits limits = {});
  // Any /api/... request (except the event stream). Never throws.
  [[nodiscard]] Response handle(const Request& request) const;
  // The event stream's admission (its row of admin_routes.hpp): an error response, or none when admitted (and
  // then, when `study` is given, the study of ?study=<name> in it; an error response when that names none).
  [[nodiscard]] std::optional<Response> authorize_admin(const Request& request, Service** study = nullptr) const;
  // GET /admin?login=CODE, the one-time login link: a live CODE (spent now) becomes an owner session cookie and
  // the address bar loses it (303 to /admin); any other is counted as a wrong admin credential (303 to
  // /admin#refused, or /admin#locked while the address is locked out).
  [[nodiscard]] Response admin_link(const Request& request) const;
  // The error of the current exception as a response (the one place errors map to HTTP status).
  [[nodiscard]] static Response error_response(std::exception_ptr error);
  // The error response for a status the transport decided on its own (413 body too large, 400 malformed
  // request line or headers, 404 no route, 408, 431, …), in the same JSON form.
  [[nodiscard]] static Response status_response(int status);
  // "METHOD /pattern" of every route (the admin routes' rows of admin_routes.hpp are checked against these).
  [[nodiscard]] static std::vector<std::string> route_names();

 private:
  [[nodiscard]] Response dispatch(const Request& request) const;
  // An admin request's admission for a route of `access`: the caller (Bearer admin token: owner; the session
  // cookie: its account's role, and the X-CSRF-Token of a write) or the refusal — 429 while the address is
  // locked out, 401 without a valid credential, 403 for a wrong CSRF token, a one-time password still to change
  // or a role below the route's.
  struct Admission {
    std::optional<Principal> principal;
    std::optional<Response> refusal;
    bool credential = false;  // one was sent (a wrong one counts towards the lock-out)
  };
  [[nodiscard]] Admission admit(const Request& request, Access access) const;
  void audit(const Request& request, const AdminRoute& route, const std::string& actor, int status) const;
  // The study a request of a route's scope is for (api.cpp's Scope).
  [[nodiscard]] Service& study_of(const Request& request, int scope, const std::vector<std::string>& params) const;
  Studies& studies_;
  ApiLimits limits_;
  mutable AdminGuard admin_guard_;
};

// Messages name values briefly: the strict JSON decoder's brief() (libs/study json_input.hpp).
using study::brief;

// The token of "Authorization: Bearer <token>", or of ?token= when `query_allowed` (admin GETs: EventSource and
// download links cannot set headers). Empty when there is none.
std::string bearer_token(const Request& request, bool query_allowed);
// The admin session cookie's name, and its value in a request's Cookie header ("" when none).
inline constexpr const char* kSessionCookie = "tava_admin";
std::string session_cookie(const Request& request);
// ?study=<name> of a request, when given.
std::optional<std::string> study_query(const Request& request);

}  // namespace tava::server

// Who may call each admin route: the one table every /api/admin/ request is checked against (Api::handle) before
// its handler runs. A route missing here is refused (404), whatever api.cpp's routes hold; tests/server's
// accounts_test requires a row for every admin route of the api. To give a new admin route its role, add a row.
#pragma once

#include <string_view>

#include "tava/server/accounts.hpp"

namespace tava::server {

enum class Access {
  open,        // no credential (the login itself)
  signed_in,   // any session or the admin token, even one whose one-time password is still to change
  viewer,      // reads
  researcher,  // also excludes, makes pilot links and agent keys
  owner,       // also manages studies and accounts, reads the audit log
};

struct AdminRoute {
  std::string_view method, pattern;  // pattern: ":name" segments are parameters, as api.cpp's routes
  Access access;
  bool audit_body = true;  // the body goes into the audit log (false where it holds a password)
};

inline constexpr AdminRoute kAdminRoutes[] = {
    {"POST", "/api/admin/login", Access::open, false},
    {"POST", "/api/admin/logout", Access::signed_in},
    {"GET", "/api/admin/session", Access::signed_in},
    {"POST", "/api/admin/password", Access::signed_in, false},
    {"GET", "/api/admin/events", Access::viewer},
    {"GET", "/api/admin/participants", Access::viewer},
    {"GET", "/api/admin/participants/:id/trust", Access::viewer},
    {"POST", "/api/admin/participants/:id/exclude", Access::researcher},
    {"POST", "/api/admin/participants/:id/restore", Access::researcher},
    {"GET", "/api/admin/export/package.zip", Access::viewer},
    {"GET", "/api/admin/export/:file", Access::viewer},
    {"GET", "/api/admin/report", Access::viewer},
    {"GET", "/api/admin/agent-keys", Access::viewer},
    {"POST", "/api/admin/agent-keys", Access::researcher},
    {"POST", "/api/admin/agent-keys/:id/revoke", Access::researcher},
    {"GET", "/api/admin/pilot-links", Access::viewer},
    {"POST", "/api/admin/pilot-links", Access::researcher},
    {"POST", "/api/admin/pilot-links/:id/revoke", Access::researcher},
    {"GET", "/api/admin/studies", Access::viewer},
    {"POST", "/api/admin/studies", Access::owner},
    {"POST", "/api/admin/studies/:name/state", Access::owner},
    {"GET", "/api/admin/accounts", Access::owner},
    {"POST", "/api/admin/accounts", Access::owner},
    {"POST", "/api/admin/accounts/:name/reset", Access::owner},
    {"POST", "/api/admin/accounts/:name/remove", Access::owner},
    {"POST", "/api/admin/login-link", Access::owner},
    {"GET", "/api/admin/audit", Access::owner},
};

constexpr std::string_view to_string(Access a) {
  switch (a) {
    case Access::open:
      return "anyone";
    case Access::signed_in:
      return "any signed-in account";
    case Access::viewer:
      return "viewer";
    case Access::researcher:
      return "researcher";
    case Access::owner:
      return "owner";
  }
  return "owner";
}

// Whether `role` may call a route of `access` (open and signed_in: every role).
constexpr bool allows(Role role, Access access) {
  switch (access) {
    case Access::open:
    case Access::signed_in:
    case Access::viewer:
      return true;
    case Access::researcher:
      return role == Role::researcher || role == Role::owner;
    case Access::owner:
      return role == Role::owner;
  }
  return false;
}

}  // namespace tava::server

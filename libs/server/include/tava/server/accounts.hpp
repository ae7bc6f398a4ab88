// Admin accounts instead of one shared token (docs/api.md, "Admin accounts"): accounts with a role, passwords
// as Argon2id (libsodium's crypto_pwhash_str; a new or reset account gets a one-time password that the first
// login must replace), dashboard sessions (a random cookie value, stored as its SHA-256; a CSRF token derived
// from it), the one-time login link `tava serve` prints, and the roles each admin route needs (admin_routes.hpp).
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tava/store/trial_store.hpp"

namespace tava::server {

// Ordered: each role may do what the ones before it may.
enum class Role { viewer, researcher, owner };
std::string_view to_string(Role role);
// The role of "owner" | "researcher" | "viewer"; InvalidInput naming `what`, the value and the choices.
Role parse_role(const std::string& what, const std::string& text);

// Argon2id (crypto_pwhash_str at libsodium's interactive limits: 2 passes, 64 MiB) of a password.
std::string hash_password(const std::string& password);
// Whether `password` matches `hash` (crypto_pwhash_str_verify: the same work for a wrong one).
bool verify_password(const std::string& hash, const std::string& password);

// Who makes an admin request, once authenticated.
struct Principal {
  std::string actor;  // the account's name, "admin-token" or "login-link"
  Role role = Role::viewer;
  std::optional<std::string> account;  // none: the admin token or the login link
  bool must_change = false;            // a one-time password still in use: only the password route is open
  std::string cookie;                  // the session cookie's value; empty: the Bearer admin token
};

// A new session: the cookie's value (sent once, in Set-Cookie), its CSRF token and when it ends.
struct NewSession {
  Principal principal;
  std::string cookie, csrf;
  std::int64_t expires_ms = 0;
};

class Accounts {
 public:
  static constexpr std::chrono::hours kSessionLifetime{8};
  static constexpr std::chrono::minutes kLoginLinkLifetime{15};
  static constexpr std::size_t kMinPassword = 12, kMaxPassword = 256;

  explicit Accounts(store::TrialStore& store);

  // `tava accounts` and the owner's routes. add and reset return the new one-time password (shown once).
  // add: InvalidInput for a name not of 1–64 letters, digits, '.', '_', '-', '@' or a name already taken.
  std::string add(const std::string& name, Role role);
  std::string reset(const std::string& name);  // not_found for an unknown name; ends its sessions
  void remove(const std::string& name);        // not_found for an unknown name; ends its sessions
  std::vector<store::AccountRecord> list();

  // POST /api/admin/login: unauthorized ("name or password is wrong") for a wrong password and an unknown
  // name alike, after the same Argon2id work (an unknown name is checked against a hash of a random password).
  NewSession login(const std::string& name, const std::string& password);
  // A session with owner rights (the admin token's POST /api/admin/session, the login link).
  NewSession owner_session(const std::string& actor);
  // The account's new password (kMinPassword–kMaxPassword bytes, not the current one): its other sessions
  // end, and a new session replaces the one of `who`.
  NewSession change_password(const Principal& who, const std::string& current, const std::string& next);
  // The session of a cookie value: none when unknown or expired (`now_ms`), or when its account is gone.
  std::optional<Principal> session(const std::string& cookie, std::int64_t now_ms);
  void logout(const std::string& cookie);
  // The CSRF token of a session (X-CSRF-Token of its writes): SHA-256 of the cookie under another prefix.
  static std::string csrf_of(const std::string& cookie);
  // The hash a session is stored under.
  static std::string session_hash(const std::string& cookie);

  // The one-time login link's code (in memory: used once, kLoginLinkLifetime). consume_login_link: whether
  // `code` was a live code (it is then spent).
  std::string make_login_link();
  bool consume_login_link(const std::string& code);

  // The audit log (Api::handle writes every admin write through this).
  void append_audit(const store::AuditRecord& record) { store_.append_audit(record); }
  std::vector<store::AuditRecord> audit(std::int64_t after_seq, int limit) { return store_.audit(after_seq, limit); }

  // Argon2id verifications done (logins and password changes): the same count for a wrong password and an
  // unknown name.
  [[nodiscard]] std::int64_t verifications() const;

 private:
  NewSession open_session(Principal principal);
  const std::string& decoy_hash();
  store::TrialStore& store_;
  mutable std::mutex mutex_;
  std::string decoy_;
  std::map<std::string, std::chrono::steady_clock::time_point> links_;  // SHA-256 of a code → its end
  std::int64_t verifications_ = 0;
};

std::int64_t wall_clock_ms();  // ms since 1970 (UTC), the sessions' clock

}  // namespace tava::server

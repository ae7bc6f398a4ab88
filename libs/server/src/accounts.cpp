#include "tava/server/accounts.hpp"

#include <sodium.h>

#include <algorithm>

#include "tava/server/messages.hpp"
#include "tava/server/protect.hpp"
#include "tava/server/token_index.hpp"

namespace tava::server {

namespace {

void init_sodium() {
  static const int ok = sodium_init();
  if (ok < 0) throw Error("libsodium could not be initialised", ExitCode::software);
}

// 25 characters of a 31-letter alphabet (about 124 bits), in groups of five: read off a terminal, typed once.
std::string one_time_password() {
  init_sodium();
  static const char* alphabet = "abcdefghjkmnpqrstuvwxyz23456789";  // no 0/o, 1/l/i
  std::string out;
  for (int i = 0; i < 25; ++i) {
    if (i > 0 && i % 5 == 0) out += '-';
    out += alphabet[randombytes_uniform(31)];
  }
  return out;
}

// 256 random bits as 64 hex digits.
std::string random_secret() {
  init_sodium();
  unsigned char bytes[32];
  randombytes_buf(bytes, sizeof bytes);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (const unsigned char b : bytes) out += {hex[b >> 4], hex[b & 15]};
  return out;
}

void check_name(const std::string& name) {
  const bool ok = !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '.' || c == '_' || c == '-' || c == '@';
  });
  if (!ok) {
    throw InvalidInput("name: '" + name.substr(0, 80) +
                       "' is not an account name (1 to 64 letters, digits, '.', '_', '-', '@')");
  }
}

}  // namespace

std::int64_t wall_clock_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string_view to_string(Role role) {
  switch (role) {
    case Role::viewer:
      return "viewer";
    case Role::researcher:
      return "researcher";
    case Role::owner:
      return "owner";
  }
  return "viewer";
}

Role parse_role(const std::string& what, const std::string& text) {
  for (const Role r : {Role::owner, Role::researcher, Role::viewer}) {
    if (text == to_string(r)) return r;
  }
  throw InvalidInput(what + ": '" + text.substr(0, 80) + "' is not a role (owner, researcher or viewer)");
}

std::string hash_password(const std::string& password) {
  init_sodium();
  char out[crypto_pwhash_STRBYTES];
  if (crypto_pwhash_str(out, password.data(), password.size(), crypto_pwhash_OPSLIMIT_INTERACTIVE,
                        crypto_pwhash_MEMLIMIT_INTERACTIVE) != 0) {
    throw Error("Argon2id: out of memory hashing a password", ExitCode::software);
  }
  return out;
}

bool verify_password(const std::string& hash, const std::string& password) {
  init_sodium();
  return crypto_pwhash_str_verify(hash.c_str(), password.data(), password.size()) == 0;
}

Accounts::Accounts(store::TrialStore& store) : store_(store) {}

std::string Accounts::add(const std::string& name, Role role) {
  check_name(name);
  const std::string password = one_time_password();
  store::AccountRecord a;
  a.name = name, a.role = std::string(to_string(role)), a.password_hash = hash_password(password);
  a.must_change = true;
  if (!store_.add_account(a)) throw InvalidInput("name: an account '" + name + "' exists already");
  return password;
}

std::string Accounts::reset(const std::string& name) {
  const std::string password = one_time_password();
  if (!store_.set_password(name, hash_password(password), true))
    throw ServiceError(ErrorCode::not_found, "account '" + name.substr(0, 80) + "': no such account");
  return password;
}

void Accounts::remove(const std::string& name) {
  if (!store_.remove_account(name))
    throw ServiceError(ErrorCode::not_found, "account '" + name.substr(0, 80) + "': no such account");
}

std::vector<store::AccountRecord> Accounts::list() {
  return store_.accounts();
}

const std::string& Accounts::decoy_hash() {
  std::lock_guard lock(mutex_);
  if (decoy_.empty()) decoy_ = hash_password(random_secret());
  return decoy_;
}

NewSession Accounts::login(const std::string& name, const std::string& password) {
  const auto account = name.size() <= 64 ? store_.account(name) : std::nullopt;
  const std::string& hash = account ? account->password_hash : decoy_hash();
  const bool right = verify_password(hash, password);
  {
    std::lock_guard lock(mutex_);
    ++verifications_;
  }
  if (!account || !right) throw ServiceError(ErrorCode::unauthorized, "login: the name or the password is wrong");
  Principal p;
  p.actor = account->name, p.account = account->name, p.role = parse_role("role", account->role);
  p.must_change = account->must_change;
  return open_session(p);
}

NewSession Accounts::owner_session(const std::string& actor) {
  Principal p;
  p.actor = actor, p.role = Role::owner;
  return open_session(p);
}

NewSession Accounts::change_password(const Principal& who, const std::string& current, const std::string& next) {
  if (!who.account) {
    throw InvalidInput(
        "password: the admin token and the login link have no password to change (sign in with an "
        "account)");
  }
  const auto account = store_.account(*who.account);
  if (!account) throw ServiceError(ErrorCode::unauthorized, "account '" + *who.account + "': no longer exists");
  const bool right = verify_password(account->password_hash, current);
  {
    std::lock_guard lock(mutex_);
    ++verifications_;
  }
  // 401: counted by the per-address lock-out like a wrong login, so a taken-over session cannot guess it freely
  if (!right) throw ServiceError(ErrorCode::unauthorized, "password: the current password is wrong");
  if (next.size() < kMinPassword || next.size() > kMaxPassword) {
    throw InvalidInput("new_password: has " + std::to_string(next.size()) + " bytes, needs " +
                       std::to_string(kMinPassword) + " to " + std::to_string(kMaxPassword));
  }
  if (next == current) throw InvalidInput("new_password: must differ from the current password");
  store_.set_password(account->name, hash_password(next), false);  // ends every session of the account
  Principal p = who;
  p.must_change = false, p.cookie.clear();
  return open_session(p);
}

NewSession Accounts::open_session(Principal principal) {
  NewSession s;
  s.cookie = random_secret();
  s.csrf = csrf_of(s.cookie);
  const std::int64_t now = wall_clock_ms();
  s.expires_ms = now + std::chrono::duration_cast<std::chrono::milliseconds>(kSessionLifetime).count();
  store::AdminSessionRecord r;
  r.hash = session_hash(s.cookie), r.account = principal.account, r.expires_ms = s.expires_ms;
  store_.add_admin_session(r, now);
  principal.cookie = s.cookie;
  s.principal = std::move(principal);
  return s;
}

std::optional<Principal> Accounts::session(const std::string& cookie, std::int64_t now) {
  if (cookie.empty()) return std::nullopt;
  const auto s = store_.admin_session(session_hash(cookie));
  if (!s || s->expires_ms <= now) return std::nullopt;
  Principal p;
  p.cookie = cookie;
  if (!s->account) {
    p.actor = "login-link", p.role = Role::owner;
    return p;
  }
  const auto account = store_.account(*s->account);
  if (!account) return std::nullopt;
  p.actor = account->name, p.account = account->name, p.role = parse_role("role", account->role);
  p.must_change = account->must_change;
  return p;
}

void Accounts::logout(const std::string& cookie) {
  store_.remove_admin_session(session_hash(cookie));
}

std::string Accounts::csrf_of(const std::string& cookie) {
  return sha256_hex("tava csrf\n" + cookie);
}

std::string Accounts::session_hash(const std::string& cookie) {
  return sha256_hex("tava session\n" + cookie);
}

std::string Accounts::make_login_link() {
  const std::string code = random_secret();
  std::lock_guard lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  std::erase_if(links_, [&](const auto& l) { return l.second <= now; });
  links_[sha256_hex(code)] = now + kLoginLinkLifetime;
  return code;
}

bool Accounts::consume_login_link(const std::string& code) {
  std::lock_guard lock(mutex_);
  const auto it = links_.find(sha256_hex(code));
  if (it == links_.end()) return false;
  const bool live = it->second > std::chrono::steady_clock::now();
  links_.erase(it);
  return live;
}

std::int64_t Accounts::verifications() const {
  std::lock_guard lock(mutex_);
  return verifications_;
}

}  // namespace tava::server

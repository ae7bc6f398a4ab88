// What keeps a stranger from abusing a study that is open on the internet (docs/api.md, Security): the hash the
// agent keys and pilot links are stored under, recruitment ids in one canonical form, the per-address
// enrolment rate limit, and the fast-answer data-quality flag. Pure functions and one small thread-safe class;
// the service applies them.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "tava/store/trial_store.hpp"

namespace tava::server {

// SHA-256 of `secret` as 64 lowercase hex digits (OpenSSL libcrypto). Agent keys and pilot codes are 128
// random bits, so a fast unsalted hash is the right one: no guess can be checked faster than by asking.
std::string sha256_hex(std::string_view secret);

// ---- recruitment ids -----------------------------------------------------------------------------------

// The recruitment fields, their platforms and roles: protocol.hpp's kRecruitmentKeys.

// One recruitment value as the server keeps it: the white space and invisible characters around it are
// trimmed (ASCII space; U+00A0, U+00AD, U+180E, U+2000–U+200F, U+2028–U+202F, U+205F–U+2064, U+3000, U+FEFF),
// and what is left must be 1 to 128 characters of printable ASCII (U+0020–U+007E): anything else —
// zero-width or format characters inside the id, letters of other scripts that look like Latin ones — is
// InvalidInput naming the field and the character. The platforms' ids are ASCII (Prolific: 24 hex digits;
// MTurk: upper-case letters and digits), so this refuses nothing real and closes look-alike ids.
std::string normalize_recruitment_value(const std::string& field, const std::string& value);

// Every given field normalised, and the ids in their platform's canonical case (kRecruitmentKeys' `canonical`:
// PROLIFIC_PID lower case, workerId upper case; the other fields as sent, trimmed).
std::map<std::string, std::string> canonical_recruitment(const std::map<std::string, std::string>& given);

// The participant's recruitment key: the case-folded (lower-case) id of PROLIFIC_PID, else of workerId — one
// participant per id whichever field carries it. None without either.
std::optional<std::string> recruitment_key(const std::map<std::string, std::string>& canonical);

// The platform session id that goes with the key's field, case-folded: Prolific's SESSION_ID with
// PROLIFIC_PID, MTurk's assignmentId with workerId; "" when there is none.
std::string platform_session(const std::map<std::string, std::string>& recruitment);

// "prolific", "mturk" or "" (the field the recruitment key came from).
std::string recruitment_platform(const std::map<std::string, std::string>& recruitment);

// ---- enrolment rate limit --------------------------------------------------------------------------------

// Token buckets per client address: `burst` enrolments at once, refilled at `per_minute`. IPv6 addresses
// count per /64 (one host usually has a whole /64), IPv4-mapped IPv6 as the IPv4 address. Memory stays
// bounded: buckets that are full again are dropped when the table grows, and past `max_clients` addresses
// the new ones share one bucket. Thread-safe.
class RateLimiter {
 public:
  RateLimiter(double per_minute, int burst, std::size_t max_clients = 100000);
  // Takes one enrolment of `client`: 0 when allowed, else the whole seconds until the next one is.
  int take(const std::string& client, std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());
  [[nodiscard]] bool enabled() const { return per_minute_ > 0.0; }
  // The bucket an address counts in.
  static std::string client_key(const std::string& address);

 private:
  struct Bucket {
    double tokens = 0.0;
    std::chrono::steady_clock::time_point at;
  };
  void prune(std::chrono::steady_clock::time_point now);
  double per_minute_;
  double burst_;
  std::size_t max_clients_;
  std::size_t prune_at_ = 1024;
  std::mutex mutex_;
  std::unordered_map<std::string, Bucket> buckets_;
};

// Wrong admin credentials per client address (counted as RateLimiter::client_key): the first `free_tries` in a
// row are free (typos), then each one locks the address out for 1 s, 2 s, 4 s, … at most `max_lock`; while
// locked, every admin request of the address is refused (429 with Retry-After), right token or not, and not
// counted. A right token clears the address. Each lock is reported through `log` (one line). Memory stays
// bounded as RateLimiter's. Thread-safe.
class AdminGuard {
 public:
  using Clock = std::chrono::steady_clock;
  explicit AdminGuard(int free_tries = 5, std::chrono::seconds max_lock = std::chrono::seconds(900),
                      std::size_t max_clients = 100000);
  // Whole seconds the address is still locked out for (0: not locked).
  int locked_for(const std::string& client, Clock::time_point now = Clock::now());
  // A wrong credential from `client`: the seconds it is now locked out for (0: still free).
  int failed(const std::string& client, Clock::time_point now = Clock::now());
  void succeeded(const std::string& client);
  std::function<void(const std::string& line)> log;

 private:
  struct Record {
    int failures = 0;
    Clock::time_point until, last;
  };
  int free_tries_;
  std::chrono::seconds max_lock_;
  std::size_t max_clients_;
  std::mutex mutex_;
  std::unordered_map<std::string, Record> records_;
};

// ---- data quality ----------------------------------------------------------------------------------------

// Milliseconds since 1970 of a store timestamp (UTC, "2026-12-13T07:40:12.345Z"); none if it is not one.
std::optional<std::int64_t> timestamp_ms(const std::string& text);

// The median gap in ms between consecutive stored answers (choice, trust report, next choice, …) within each
// mission of one participant, pooled over the missions; none with fewer than `min_gaps` gaps (fewer than
// three sites answered: too little to judge).
std::optional<double> median_answer_gap_ms(const std::vector<store::TrialTimes>& trials, std::size_t min_gaps = 5);

}  // namespace tava::server

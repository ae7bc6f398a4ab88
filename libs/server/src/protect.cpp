#include "tava/server/protect.hpp"

#include <arpa/inet.h>
#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "tava/core/error.hpp"
#include "tava/protocol/protocol.hpp"

namespace tava::server {

std::string sha256_hex(std::string_view secret) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  if (EVP_Digest(secret.data(), secret.size(), digest, &size, EVP_sha256(), nullptr) != 1) {
    throw Error("libcrypto: SHA-256 failed", ExitCode::software);
  }
  static const char* hex = "0123456789abcdef";
  std::string out;
  out.reserve(2 * size);
  for (unsigned int i = 0; i < size; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 15u];
  }
  return out;
}

// ---- recruitment ids -----------------------------------------------------------------------------------

namespace {

// White space and invisible (zero-width, format) characters that are trimmed from both ends.
bool trimmed(char32_t c) {
  return c == 0x20 || c == 0xA0 || c == 0xAD || c == 0x180E || (c >= 0x2000 && c <= 0x200F) ||
         (c >= 0x2028 && c <= 0x202F) || (c >= 0x205F && c <= 0x2064) || c == 0x3000 || c == 0xFEFF;
}

struct CodePoint {
  char32_t value;
  std::size_t begin, end;  // byte offsets
};

// UTF-8 → code points; none when the bytes are not UTF-8.
std::optional<std::vector<CodePoint>> decode(const std::string& s) {
  std::vector<CodePoint> out;
  std::size_t i = 0;
  while (i < s.size()) {
    const auto b = static_cast<unsigned char>(s[i]);
    int n = 0;
    char32_t c = 0;
    if (b < 0x80)
      n = 1, c = b;
    else if ((b & 0xE0) == 0xC0)
      n = 2, c = b & 0x1F;
    else if ((b & 0xF0) == 0xE0)
      n = 3, c = b & 0x0F;
    else if ((b & 0xF8) == 0xF0)
      n = 4, c = b & 0x07;
    else
      return std::nullopt;
    if (i + static_cast<std::size_t>(n) > s.size()) return std::nullopt;
    for (int k = 1; k < n; ++k) {
      const auto x = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((x & 0xC0) != 0x80) return std::nullopt;
      c = (c << 6) | (x & 0x3F);
    }
    out.push_back({c, i, i + static_cast<std::size_t>(n)});
    i += static_cast<std::size_t>(n);
  }
  return out;
}

std::string code_point_name(char32_t c) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "U+%04X", static_cast<unsigned>(c));
  return buf;
}

std::string folded(std::string s, bool upper) {
  for (auto& ch : s) {
    ch = static_cast<char>(upper ? std::toupper(static_cast<unsigned char>(ch))
                                 : std::tolower(static_cast<unsigned char>(ch)));
  }
  return s;
}

std::string value_of(const std::map<std::string, std::string>& m, const std::string& key) {
  const auto it = m.find(key);
  return it == m.end() ? std::string() : it->second;
}

}  // namespace

std::string normalize_recruitment_value(const std::string& field, const std::string& value) {
  const std::string what = "recruitment." + field;
  const auto points = decode(value);
  if (!points) throw InvalidInput(what + ": is not valid UTF-8");
  std::size_t first = 0, last = points->size();
  while (first < last && trimmed((*points)[first].value)) ++first;
  while (last > first && trimmed((*points)[last - 1].value)) --last;
  if (first == last) throw InvalidInput(what + ": is empty once the white space around it is trimmed");
  for (std::size_t k = first; k < last; ++k) {
    const char32_t c = (*points)[k].value;
    if (c >= 0x20 && c <= 0x7E) continue;
    const std::string kind = c < 0x20 || (c >= 0x7F && c <= 0x9F) ? "a control character"
                             : trimmed(c)                         ? "an invisible (zero-width or format) character"
                                                                  : "a character outside printable ASCII";
    throw InvalidInput(what + ": contains " + kind + " (" + code_point_name(c) + ") at character " +
                       std::to_string(k - first + 1) +
                       "; recruitment ids are printable ASCII (U+0020 to U+007E), as the platforms issue them");
  }
  const std::size_t begin = (*points)[first].begin, end = (*points)[last - 1].end;
  return value.substr(begin, end - begin);
}

std::map<std::string, std::string> canonical_recruitment(const std::map<std::string, std::string>& given) {
  std::map<std::string, std::string> out;
  for (const auto& [field, value] : given) {
    std::string v = normalize_recruitment_value(field, value);
    if (const auto key = protocol::recruitment_key_from_string(field)) {
      const protocol::Case canonical = protocol::info(*key).canonical;
      if (canonical != protocol::Case::as_given) v = folded(v, canonical == protocol::Case::upper);
    }
    out[field] = v;
  }
  return out;
}

namespace {
// The participant id key of the first platform whose participant id is given (kRecruitmentKeys' order).
const protocol::RecruitmentKeyInfo* participant_key(const std::map<std::string, std::string>& recruitment) {
  for (const auto& k : protocol::kRecruitmentKeys) {
    if (k.role == protocol::RecruitmentRole::participant && !value_of(recruitment, std::string(k.name)).empty())
      return &k;
  }
  return nullptr;
}
}  // namespace

std::optional<std::string> recruitment_key(const std::map<std::string, std::string>& canonical) {
  const auto* k = participant_key(canonical);
  if (k == nullptr) return std::nullopt;
  return folded(value_of(canonical, std::string(k->name)), false);
}

std::string recruitment_platform(const std::map<std::string, std::string>& recruitment) {
  const auto* k = participant_key(recruitment);
  return k == nullptr ? std::string() : std::string(k->platform);
}

std::string platform_session(const std::map<std::string, std::string>& recruitment) {
  const std::string platform = recruitment_platform(recruitment);
  std::string session;
  for (const auto& k : protocol::kRecruitmentKeys) {
    if (k.platform == platform && k.role == protocol::RecruitmentRole::session)
      session = value_of(recruitment, std::string(k.name));
  }
  // Rows stored before the ids were normalised may hold white space around it.
  std::size_t a = 0, b = session.size();
  while (a < b && session[a] == ' ') ++a;
  while (b > a && session[b - 1] == ' ') --b;
  return folded(session.substr(a, b - a), false);
}

// ---- enrolment rate limit --------------------------------------------------------------------------------

RateLimiter::RateLimiter(double per_minute, int burst, std::size_t max_clients)
    : per_minute_(per_minute), burst_(std::max(1, burst)), max_clients_(std::max<std::size_t>(1, max_clients)) {}

std::string RateLimiter::client_key(const std::string& address) {
  in6_addr v6{};
  if (::inet_pton(AF_INET6, address.c_str(), &v6) == 1) {
    const unsigned char* b = v6.s6_addr;
    const bool mapped =
        std::all_of(b, b + 10, [](unsigned char x) { return x == 0; }) && b[10] == 0xff && b[11] == 0xff;
    char text[INET6_ADDRSTRLEN];
    if (mapped) {
      std::snprintf(text, sizeof text, "%u.%u.%u.%u", b[12], b[13], b[14], b[15]);
      return text;
    }
    in6_addr prefix{};
    std::copy(b, b + 8, prefix.s6_addr);
    if (::inet_ntop(AF_INET6, &prefix, text, sizeof text) == nullptr) return address;
    return std::string(text) + "/64";
  }
  return address;  // IPv4 (or whatever the transport gave: counted as it is)
}

void RateLimiter::prune(std::chrono::steady_clock::time_point now) {
  const double refill_s = burst_ * 60.0 / per_minute_;  // a bucket is full again after this long
  for (auto it = buckets_.begin(); it != buckets_.end();) {
    const double idle = std::chrono::duration<double>(now - it->second.at).count();
    if (it->second.tokens + idle * per_minute_ / 60.0 >= burst_ || idle >= refill_s)
      it = buckets_.erase(it);
    else
      ++it;
  }
  prune_at_ = std::max<std::size_t>(1024, 2 * buckets_.size());
}

int RateLimiter::take(const std::string& client, std::chrono::steady_clock::time_point now) {
  if (!enabled()) return 0;
  std::string key = client_key(client);
  std::lock_guard lock(mutex_);
  auto it = buckets_.find(key);
  if (it == buckets_.end()) {
    if (buckets_.size() >= prune_at_) prune(now);
    if (buckets_.size() >= max_clients_) key = "(overflow)";  // past the bound: new addresses share one bucket
    it = buckets_.find(key);
    if (it == buckets_.end()) it = buckets_.emplace(key, Bucket{burst_, now}).first;
  }
  Bucket& b = it->second;
  const double elapsed = std::chrono::duration<double>(now - b.at).count();
  b.tokens = std::min(burst_, b.tokens + std::max(0.0, elapsed) * per_minute_ / 60.0);
  b.at = now;
  if (b.tokens >= 1.0) {
    b.tokens -= 1.0;
    return 0;
  }
  return std::max(1, static_cast<int>(std::ceil((1.0 - b.tokens) * 60.0 / per_minute_)));
}

// ---- wrong admin credentials ------------------------------------------------------------------------------

AdminGuard::AdminGuard(int free_tries, std::chrono::seconds max_lock, std::size_t max_clients)
    : free_tries_(std::max(0, free_tries)), max_lock_(max_lock), max_clients_(std::max<std::size_t>(1, max_clients)) {}

namespace {
int seconds_left(AdminGuard::Clock::time_point until, AdminGuard::Clock::time_point now) {
  if (until <= now) return 0;
  return static_cast<int>(std::ceil(std::chrono::duration<double>(until - now).count()));
}
}  // namespace

int AdminGuard::locked_for(const std::string& client, Clock::time_point now) {
  const std::string key = RateLimiter::client_key(client);
  std::lock_guard lock(mutex_);
  auto it = records_.find(key);
  if (it == records_.end()) it = records_.find("(overflow)");
  return it == records_.end() ? 0 : seconds_left(it->second.until, now);
}

int AdminGuard::failed(const std::string& client, Clock::time_point now) {
  std::string key = RateLimiter::client_key(client);
  int locked = 0, failures = 0;
  {
    std::lock_guard lock(mutex_);
    if (!records_.count(key) && records_.size() >= max_clients_) {
      // Records of addresses that are not locked and last failed an hour ago go first; past the bound, new
      // addresses share one record.
      for (auto it = records_.begin(); it != records_.end();) {
        if (it->second.until <= now && now - it->second.last > std::chrono::hours(1))
          it = records_.erase(it);
        else
          ++it;
      }
      if (records_.size() >= max_clients_) key = "(overflow)";
    }
    Record& r = records_[key];
    r.last = now;
    failures = ++r.failures;
    if (r.failures > free_tries_) {
      const int doublings = std::min(r.failures - free_tries_ - 1, 30);
      const auto lock_for =
          std::min<std::chrono::seconds>(std::chrono::seconds(std::int64_t{1} << doublings), max_lock_);
      r.until = now + lock_for;
      locked = static_cast<int>(lock_for.count());
    }
  }
  if (locked > 0 && log) {
    log("admin credentials: " + std::to_string(failures) + " wrong in a row from " + key + "; locked out for " +
        std::to_string(locked) + " s");
  }
  return locked;
}

void AdminGuard::succeeded(const std::string& client) {
  const std::string key = RateLimiter::client_key(client);
  std::lock_guard lock(mutex_);
  records_.erase(key);
}

// ---- data quality ----------------------------------------------------------------------------------------

std::optional<std::int64_t> timestamp_ms(const std::string& text) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0, ms = 0;
  char z = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3d%c", &y, &mo, &d, &h, &mi, &s, &ms, &z) != 8 || z != 'Z') {
    return std::nullopt;
  }
  std::tm tm{};
  tm.tm_year = y - 1900, tm.tm_mon = mo - 1, tm.tm_mday = d, tm.tm_hour = h, tm.tm_min = mi, tm.tm_sec = s;
  const std::time_t t = ::timegm(&tm);
  return static_cast<std::int64_t>(t) * 1000 + ms;
}

std::optional<double> median_answer_gap_ms(const std::vector<store::TrialTimes>& trials, std::size_t min_gaps) {
  std::vector<double> gaps;
  std::optional<std::int64_t> previous;
  int mission = -1;
  for (const auto& t : trials) {  // by mission, site
    if (t.mission != mission) previous.reset(), mission = t.mission;
    for (const std::string* at : {&t.chosen_at, t.reported_at ? &*t.reported_at : nullptr}) {
      if (at == nullptr) break;
      const auto ms = timestamp_ms(*at);
      if (!ms) {
        previous.reset();
        continue;
      }
      if (previous) gaps.push_back(static_cast<double>(*ms - *previous));
      previous = ms;
    }
    if (!t.reported_at) previous.reset();  // the next answer of this mission cannot follow a missing one
  }
  if (gaps.size() < min_gaps || gaps.empty()) return std::nullopt;
  std::sort(gaps.begin(), gaps.end());
  const std::size_t n = gaps.size();
  return n % 2 == 1 ? gaps[n / 2] : (gaps[n / 2 - 1] + gaps[n / 2]) / 2.0;
}

}  // namespace tava::server

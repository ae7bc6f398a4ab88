#include "access_log.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>

#include "tava/server/api.hpp"

namespace tava::server {

void AccessLog::write(const std::string& client, const std::string& method, const std::string& path, int status,
                      double ms) {
  if (!out_.is_open()) return;
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto millis = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[64];
  std::snprintf(stamp, sizeof stamp, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(millis));
  const Json line = {{"at", stamp},
                     {"client", client},
                     {"method", brief(method, 16)},
                     {"path", brief(path, 200)},
                     {"status", status},
                     {"ms", std::round(ms * 100) / 100}};
  std::lock_guard lock(mutex_);
  out_ << line.dump() << '\n';
  if (now - flushed_ > std::chrono::seconds(1)) {
    out_.flush();
    flushed_ = now;
  }
}

}  // namespace tava::server

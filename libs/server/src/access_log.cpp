#include "access_log.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>

#include "tava/server/api.hpp"
#include "utc_time.hpp"

namespace tava::server {

void AccessLog::write(const std::string& client, const std::string& method, const std::string& path, int status,
                      double ms) {
  if (!out_.is_open()) return;
  const auto now = std::chrono::system_clock::now();
  const Json line = {{"at", utc_now()},          {"client", client}, {"method", brief(method, 16)},
                     {"path", brief(path, 200)}, {"status", status}, {"ms", std::round(ms * 100) / 100}};
  std::lock_guard lock(mutex_);
  out_ << line.dump() << '\n';
  if (now - flushed_ > std::chrono::seconds(1)) {
    out_.flush();
    flushed_ = now;
  }
}

}  // namespace tava::server

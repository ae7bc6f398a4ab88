// The access log of `tava serve --access-log FILE` (docs/deploy.md).
#pragma once

#include <chrono>
#include <fstream>
#include <mutex>
#include <string>

#include "tava/core/error.hpp"

namespace tava::server {

// One JSON line per request (`--access-log`): when, who (the client address after --trusted-proxy), what
// (the path without its query: admin links carry the token there), the status and the time taken. Written
// through a buffer, flushed with the first line a second after the last flush, and at shutdown.
class AccessLog {
 public:
  explicit AccessLog(const std::string& path) {
    if (path.empty()) return;
    out_.open(path, std::ios::app | std::ios::binary);
    if (!out_) throw Error("--access-log: cannot open " + path + " for appending", ExitCode::io);
  }
  ~AccessLog() {
    std::lock_guard lock(mutex_);
    if (out_.is_open()) out_.flush();
  }
  AccessLog(const AccessLog&) = delete;
  AccessLog& operator=(const AccessLog&) = delete;
  [[nodiscard]] bool enabled() const { return out_.is_open(); }
  void write(const std::string& client, const std::string& method, const std::string& path, int status, double ms);

 private:
  std::mutex mutex_;
  std::ofstream out_;
  std::chrono::system_clock::time_point flushed_{};
};

}  // namespace tava::server

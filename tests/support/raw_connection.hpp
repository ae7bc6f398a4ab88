// One TCP connection to the server on loopback from a chosen source address (127.0.0.2, … are other clients
// for the per-address limits), for tests that send an attack's real bytes and read what comes back with bounded
// waits. Header only.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <string>

namespace tava::test {

class RawConnection {
 public:
  using Clock = std::chrono::steady_clock;
  using ms = std::chrono::milliseconds;

  explicit RawConnection(int port, const std::string& source = "127.0.0.1") {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in from{};
    from.sin_family = AF_INET;
    ::inet_pton(AF_INET, source.c_str(), &from.sin_addr);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&from), sizeof from);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&to), sizeof to) == 0;
  }
  ~RawConnection() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;
  RawConnection(RawConnection&& o) noexcept : fd_(o.fd_), connected_(o.connected_), received_(std::move(o.received_)) {
    o.fd_ = -1;
  }

  [[nodiscard]] int fd() const { return fd_; }
  [[nodiscard]] bool connected() const { return connected_; }
  // False once the server stopped taking bytes (it answered and closed).
  bool send(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const auto n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }
  // Whether the server has sent bytes or closed the connection within `wait`.
  [[nodiscard]] bool readable(ms wait = ms(0)) const {
    pollfd p{fd_, POLLIN, 0};
    return ::poll(&p, 1, static_cast<int>(wait.count())) > 0;
  }
  // Whether bytes have come (read or waiting) or the server closed, now.
  [[nodiscard]] bool answered() const { return !received_.empty() || readable(); }
  // Reads what arrives within `wait`; true when the server closed the connection meanwhile.
  bool read_for(ms wait) {
    const auto until = Clock::now() + wait;
    for (;;) {
      const auto left = std::chrono::duration_cast<ms>(until - Clock::now());
      if (left.count() <= 0 || !readable(left)) return false;
      if (!receive()) return true;
    }
  }
  // Reads until the server closes or `wait` passes; true when it closed.
  bool read_until_closed(ms wait = ms(5000)) {
    const auto until = Clock::now() + wait;
    while (Clock::now() < until) {
      if (!readable(std::max(ms(1), std::chrono::duration_cast<ms>(until - Clock::now())))) continue;
      if (!receive()) return true;
    }
    return false;
  }
  // Reads until one whole response (headers + Content-Length bytes) is in, or `wait` has passed.
  std::string response(ms wait = ms(5000)) {
    const auto until = Clock::now() + wait;
    while (!complete() && Clock::now() < until) {
      if (!readable(std::max(ms(1), std::chrono::duration_cast<ms>(until - Clock::now())))) continue;
      if (!receive()) break;
    }
    return received_;
  }
  [[nodiscard]] const std::string& received() const { return received_; }

 private:
  // One read of what is there; false when the server closed (or the read failed).
  bool receive() {
    char buf[65536];
    const auto n = ::recv(fd_, buf, sizeof buf, 0);
    if (n <= 0) return false;
    received_.append(buf, static_cast<std::size_t>(n));
    return true;
  }
  [[nodiscard]] bool complete() const {
    const auto end = received_.find("\r\n\r\n");
    if (end == std::string::npos) return false;
    std::string head = received_.substr(0, end);
    for (auto& ch : head) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    const auto cl = head.find("\r\ncontent-length:");
    return cl == std::string::npos || received_.size() >= end + 4 + std::stoul(head.substr(cl + 17));
  }
  int fd_ = -1;
  bool connected_ = false;
  std::string received_;
};

}  // namespace tava::test

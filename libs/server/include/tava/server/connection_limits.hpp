// The open connections the transport holds (http_server.cpp): caps in all, per client address, per IPv6 /64
// and per IPv4 /24, and the eviction that keeps room for new clients when the total cap is nearly reached.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <unordered_map>

namespace tava::server {

struct ConnectionCaps {
  std::size_t total = 10000, per_client = 256;
  std::size_t per_64 = 1024, per_24 = 0;  // 0: no cap
  double pressure = 0.8;                  // of `total`: from here on each new connection evicts one
};

class ConnectionLimits {
 public:
  using Clock = std::chrono::steady_clock;
  using Id = std::uint64_t;  // 0: none

  explicit ConnectionLimits(ConnectionCaps caps);

  // A new connection from `client` (`proxy`: a trusted proxy, held to the total cap only); 0 when refused.
  // From `pressure` × total on, and always at the total cap, it first evicts one connection that is idle or
  // has not completed a request: of the client address holding the most, the one waiting longest (never a
  // trusted proxy's: they carry many clients).
  Id acquire(const std::string& client, bool proxy);
  // How the connection is closed when evicted: called once, under the limits' lock (it must only post work).
  void attach(Id id, std::function<void()> evict);
  // A request of the connection is being answered (it is not evicted then) / it waits for its next request.
  void busy(Id id);
  void idle(Id id);
  void release(Id id);  // the connection is gone (nothing when it was evicted)

  [[nodiscard]] std::size_t total() const;
  [[nodiscard]] std::size_t evicted() const;

  // "2001:db8:1:2::/64" for an IPv6 address, "192.0.2.0/24" for IPv4, "" for none.
  static std::string network(const std::string& address);

 private:
  struct Entry {
    std::string client, net;
    bool proxy = false, busy = false;
    Clock::time_point since;  // idle or reading a request since
    std::function<void()> evict;
  };
  bool evict_one();  // under the lock
  void forget(const Entry& e);

  ConnectionCaps caps_;
  std::size_t pressure_at_;
  mutable std::mutex mutex_;
  Id next_ = 1;
  std::size_t evicted_ = 0;
  std::unordered_map<Id, Entry> entries_;
  std::unordered_map<std::string, std::size_t> per_client_, per_net_;
};

}  // namespace tava::server

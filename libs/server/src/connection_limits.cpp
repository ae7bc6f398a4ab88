#include "tava/server/connection_limits.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cmath>

namespace tava::server {

ConnectionLimits::ConnectionLimits(ConnectionCaps caps)
    : caps_(caps),
      pressure_at_(std::max<std::size_t>(
          1, static_cast<std::size_t>(std::floor(caps.pressure * static_cast<double>(caps.total))))) {}

std::string ConnectionLimits::network(const std::string& address) {
  in6_addr v6{};
  in_addr v4{};
  char text[INET6_ADDRSTRLEN];
  if (::inet_pton(AF_INET, address.c_str(), &v4) == 1) {
    v4.s_addr &= htonl(0xFFFFFF00u);
    return ::inet_ntop(AF_INET, &v4, text, sizeof text) ? std::string(text) + "/24" : "";
  }
  if (::inet_pton(AF_INET6, address.c_str(), &v6) == 1) {
    std::fill(v6.s6_addr + 8, v6.s6_addr + 16, 0);
    return ::inet_ntop(AF_INET6, &v6, text, sizeof text) ? std::string(text) + "/64" : "";
  }
  return "";
}

ConnectionLimits::Id ConnectionLimits::acquire(const std::string& client, bool proxy) {
  const std::string net = proxy ? std::string() : network(client);
  const bool v6 = net.size() > 3 && net.compare(net.size() - 3, 3, "/64") == 0;
  const std::size_t net_cap = v6 ? caps_.per_64 : caps_.per_24;
  std::lock_guard lock(mutex_);
  if (!proxy) {
    if (const auto it = per_client_.find(client); it != per_client_.end() && it->second >= caps_.per_client) return 0;
    if (net_cap > 0 && !net.empty()) {
      if (const auto it = per_net_.find(net); it != per_net_.end() && it->second >= net_cap) return 0;
    }
  }
  if (entries_.size() >= pressure_at_) evict_one();
  if (entries_.size() >= caps_.total) return 0;
  const Id id = next_++;
  entries_.emplace(id, Entry{client, net, proxy, false, Clock::now(), {}});
  ++per_client_[client];
  if (!net.empty()) ++per_net_[net];
  return id;
}

bool ConnectionLimits::evict_one() {
  Entry* victim = nullptr;
  Id victim_id = 0;
  std::size_t victim_count = 0;
  for (auto& [id, e] : entries_) {
    if (e.busy || e.proxy || !e.evict) continue;  // a proxy's connections carry many clients
    const std::size_t count = per_client_[e.client];
    if (!victim || count > victim_count || (count == victim_count && e.since < victim->since)) {
      victim = &e, victim_id = id, victim_count = count;
    }
  }
  if (!victim) return false;
  victim->evict();
  forget(*victim);
  entries_.erase(victim_id);
  ++evicted_;
  return true;
}

void ConnectionLimits::forget(const Entry& e) {
  if (const auto it = per_client_.find(e.client); it != per_client_.end() && --it->second == 0) per_client_.erase(it);
  if (e.net.empty()) return;
  if (const auto it = per_net_.find(e.net); it != per_net_.end() && --it->second == 0) per_net_.erase(it);
}

void ConnectionLimits::attach(Id id, std::function<void()> evict) {
  std::lock_guard lock(mutex_);
  if (const auto it = entries_.find(id); it != entries_.end()) it->second.evict = std::move(evict);
}

void ConnectionLimits::busy(Id id) {
  std::lock_guard lock(mutex_);
  if (const auto it = entries_.find(id); it != entries_.end()) it->second.busy = true;
}

void ConnectionLimits::idle(Id id) {
  std::lock_guard lock(mutex_);
  if (const auto it = entries_.find(id); it != entries_.end()) {
    it->second.busy = false;
    it->second.since = Clock::now();
  }
}

void ConnectionLimits::release(Id id) {
  std::lock_guard lock(mutex_);
  const auto it = entries_.find(id);
  if (it == entries_.end()) return;
  forget(it->second);
  entries_.erase(it);
}

std::size_t ConnectionLimits::total() const {
  std::lock_guard lock(mutex_);
  return entries_.size();
}

std::size_t ConnectionLimits::evicted() const {
  std::lock_guard lock(mutex_);
  return evicted_;
}

}  // namespace tava::server

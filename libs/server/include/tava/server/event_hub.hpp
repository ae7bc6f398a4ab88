// The admin dashboard's server-sent events, in memory (no HTTP here: http_server.cpp streams them).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace tava::server {

// Server-sent events for the admin dashboard: a bounded log of events with sequence numbers. Readers never
// block: they subscribe a callback that is called after every publish (and at close), then take() what is new.
class EventHub {
 public:
  struct Event {
    std::uint64_t id = 0;
    std::string name, data;  // data: one line of JSON
  };
  void publish(const std::string& name, const std::string& data);
  // Events after `cursor` (advanced to the newest); empty optional once closed.
  std::optional<std::vector<Event>> take(std::uint64_t& cursor);
  [[nodiscard]] std::uint64_t head();
  // `notify` is called, without the hub's lock, after each publish and at close, until unsubscribe(id).
  std::uint64_t subscribe(std::function<void()> notify);
  void unsubscribe(std::uint64_t id);
  void close();  // notifies every subscriber; take() is empty from then on (shutdown)

 private:
  void notify_all();
  std::mutex mutex_;
  std::deque<Event> events_;
  std::uint64_t next_ = 1;
  bool closed_ = false;
  std::uint64_t next_subscriber_ = 1;
  std::map<std::uint64_t, std::shared_ptr<std::function<void()>>> subscribers_;
};

}  // namespace tava::server

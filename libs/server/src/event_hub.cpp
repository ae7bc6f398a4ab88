#include "tava/server/event_hub.hpp"

namespace tava::server {

void EventHub::publish(const std::string& name, const std::string& data) {
  {
    std::lock_guard lock(mutex_);
    events_.push_back({next_++, name, data});
    while (events_.size() > 1000) events_.pop_front();
  }
  notify_all();
}

std::optional<std::vector<EventHub::Event>> EventHub::take(std::uint64_t& cursor) {
  std::lock_guard lock(mutex_);
  if (closed_) return std::nullopt;
  std::vector<Event> out;
  for (const auto& e : events_) {
    if (e.id > cursor) out.push_back(e);
  }
  cursor = next_ - 1;
  return out;
}

std::uint64_t EventHub::head() {
  std::lock_guard lock(mutex_);
  return next_ - 1;
}

std::uint64_t EventHub::subscribe(std::function<void()> notify) {
  std::lock_guard lock(mutex_);
  const std::uint64_t id = next_subscriber_++;
  subscribers_.emplace(id, std::make_shared<std::function<void()>>(std::move(notify)));
  return id;
}

void EventHub::unsubscribe(std::uint64_t id) {
  std::lock_guard lock(mutex_);
  subscribers_.erase(id);
}

void EventHub::notify_all() {
  std::vector<std::shared_ptr<std::function<void()>>> subscribers;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, f] : subscribers_) subscribers.push_back(f);
  }
  for (const auto& f : subscribers) (*f)();
}

void EventHub::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  notify_all();
}

}  // namespace tava::server

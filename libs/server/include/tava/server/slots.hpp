// One slot per key (a participant's or an agent's id): its lock, under which the key's calls run one at a time,
// and what the key keeps in memory (Slot's other members). Slots live as long as the server.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace tava::server {

template <class Slot>
class Slots {
 public:
  std::shared_ptr<Slot> get(const std::string& key) {
    std::lock_guard lock(mutex_);
    auto& slot = slots_[key];
    if (!slot) slot = std::make_shared<Slot>();
    return slot;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<Slot>> slots_;
};

}  // namespace tava::server

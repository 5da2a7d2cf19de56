#include "store/change_feed.h"

#include <chrono>

namespace pdsfem::service {

std::int64_t ChangeFeed::generation() const {
  std::lock_guard lock(mutex_);
  return generation_;
}

void ChangeFeed::on_commit(std::int64_t total_changes) {
  {
    std::lock_guard lock(mutex_);
    if (total_changes == total_changes_) return;
    total_changes_ = total_changes;
    ++generation_;
  }
  changed_.notify_all();
}

std::int64_t ChangeFeed::wait(std::int64_t seen, double seconds) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, std::chrono::duration<double>(seconds), [&] { return closed_ || generation_ != seen; });
  return generation_;
}

void ChangeFeed::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

}  // namespace pdsfem::service

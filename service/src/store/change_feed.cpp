#include "store/change_feed.h"

#include <chrono>
#include <cstring>

namespace pdsfem::service {

std::int64_t ChangeFeed::generation() const {
  std::lock_guard lock(mutex_);
  return generation_;
}

void ChangeFeed::on_row_changed(const char* table) {
  std::lock_guard lock(mutex_);
  if (std::strcmp(table, "leases") != 0) changed_rows_ = true;
}

void ChangeFeed::on_commit() {
  {
    std::lock_guard lock(mutex_);
    if (!changed_rows_) return;
    changed_rows_ = false;
    ++generation_;
  }
  changed_.notify_all();
}

void ChangeFeed::on_rollback() {
  std::lock_guard lock(mutex_);
  changed_rows_ = false;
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

// A generation counter that moves on every commit to the store, and a way to wait for it to move:
// the dashboard's watch endpoint (GET /api/v1/events) holds a request until the store changes, so
// a browser hears of progress as it is written without polling every job.
//
// The counter starts at 1 in each daemon process; a client that presents a generation from an
// earlier process (one larger than the current value) is answered at once, so it resynchronises
// rather than waiting for a number that will not come.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace pdsfem::service {

class ChangeFeed {
 public:
  // The current generation.
  std::int64_t generation() const;
  // Called for every row a statement changes (SQLite's update hook), with its table: rows of any
  // table but `leases` mark the open transaction as a change. A lease renewal alone (every 2 s
  // while a run lives) is bookkeeping nobody watches, so it wakes no one.
  void on_row_changed(const char* table);
  // Called on every commit: a commit that changed watched rows advances the generation and wakes
  // the waiters.
  void on_commit();
  // Called on every rollback: its changes never happened.
  void on_rollback();
  // Waits until the generation differs from `seen`, `seconds` pass, or close() is called, and
  // returns the generation then.
  std::int64_t wait(std::int64_t seen, double seconds);
  // Wakes every waiter and makes later waits return at once: the daemon is stopping.
  void close();

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::int64_t generation_ = 1;
  bool changed_rows_ = false;  // in the open transaction (the store's one connection)
  bool closed_ = false;
};

}  // namespace pdsfem::service

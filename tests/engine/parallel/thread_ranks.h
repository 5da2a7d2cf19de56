// Test helper: the ranks of a decomposed run as threads of one process, so that its collectives run
// (and its allocations can be counted) without MPI. In each collective a rank posts where its data
// lie, meets the others, reads theirs, and meets them again before anyone's data may change: the
// same values in the same order as MPI's collectives give. A rank that breaks the protocol
// aborts the process (the others would otherwise wait for it forever, or read what a rank posted
// for another call): ranks in different collectives, or at different counts of them; a message of
// the wrong size; a peer that does not name it; a gather whose send buffer lies in its receive
// buffer, which MPI forbids and threads would not notice.
#pragma once

#include <algorithm>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "pdsfem/ranks.h"
#include "pdsfem/scene.h"
#include "pdsfem/scratch.h"
#include "pdsfem/simulation.h"

namespace pdsfem::testing {

class ThreadRanks {
 public:
  explicit ThreadRanks(int size) : size_(size), posts_(static_cast<std::size_t>(size)) {
    for (int r = 0; r < size; ++r) ranks_.push_back(std::make_shared<Rank>(*this, r));
  }
  // Rank r, for SimulationOptions::ranks (the group must outlive it).
  std::shared_ptr<Ranks> rank(int r) { return ranks_[static_cast<std::size_t>(r)]; }
  int size() const { return size_; }

  // The decomposed run of `scene`: each rank's simulation built and handed to per_rank(r, sim) on a
  // thread of its own, one OpenMP thread a rank, and all of them waited for. A rank whose set-up
  // fails aborts the process (the others would wait for it forever).
  template <typename PerRank>
  void run_each(const Scene& scene, const PerRank& per_rank) {
    std::vector<std::thread> threads;
    for (int r = 0; r < size_; ++r)
      threads.emplace_back([this, &scene, &per_rank, r] {
        SimulationOptions options;
        options.threads = 1;
        options.ranks = rank(r);
        Result<std::unique_ptr<Simulation>> sim = Simulation::create(scene, options);
        if (!sim.is_ok()) {
          std::fprintf(stderr, "ThreadRanks, rank %d: %s\n", r, sim.status().to_string().c_str());
          std::abort();
        }
        per_rank(r, **sim);
      });
    for (std::thread& t : threads) t.join();
  }

 private:
  enum class Kind { kExchange, kGather, kMax };
  struct Post {
    Kind kind = Kind::kMax;
    std::uint64_t call = 0;  // how many collectives this rank has entered, this one included
    const double* values = nullptr;
    std::size_t count = 0;
    const std::vector<int>* peers = nullptr;
    const std::vector<std::vector<double>>* send = nullptr;
    double value = 0;
  };

  class Rank final : public Ranks {
   public:
    Rank(ThreadRanks& group, int rank) : group_(group), rank_(rank) {}
    int rank() const override { return rank_; }
    int size() const override { return group_.size_; }

    void exchange(const std::vector<int>& peers, const std::vector<std::vector<double>>& send,
                  std::vector<std::vector<double>>& recv) override {
      Post& mine = enter(Kind::kExchange);
      mine.peers = &peers;
      mine.send = &send;
      met();
      for (std::size_t i = 0; i < peers.size(); ++i) {
        const Post& theirs = group_.posts_[static_cast<std::size_t>(peers[i])];
        const auto at = std::find(theirs.peers->begin(), theirs.peers->end(), rank_);
        if (at == theirs.peers->end()) fail("a peer that does not trade with this rank");
        const std::vector<double>& message = (*theirs.send)[static_cast<std::size_t>(at - theirs.peers->begin())];
        if (message.size() != recv[i].size()) fail("a message of the wrong size");
        std::copy(message.begin(), message.end(), recv[i].begin());
      }
      group_.meet();
    }

    void all_gather(std::span<const double> values, std::vector<double>& all) override {
      const std::less<const double*> before;  // a total order even on pointers into different arrays
      if (!values.empty() && before(values.data(), all.data() + all.capacity()) &&
          before(all.data(), values.data() + values.size()))
        fail("a gather whose send buffer lies in its receive buffer");
      Post& mine = enter(Kind::kGather);
      mine.values = values.data();
      mine.count = values.size();
      met();
      std::size_t total = 0;
      for (const Post& p : group_.posts_) total += p.count;
      resize_scratch(all, total);
      double* out = all.data();
      for (const Post& p : group_.posts_) out = std::copy(p.values, p.values + p.count, out);
      group_.meet();
    }

    double all_max(double value) override {
      enter(Kind::kMax).value = value;
      met();
      double largest = value;
      for (const Post& p : group_.posts_) largest = std::max(largest, p.value);
      group_.meet();
      return largest;
    }

   private:
    Post& enter(Kind kind) {
      Post& mine = group_.posts_[static_cast<std::size_t>(rank_)];
      mine.kind = kind;
      mine.call += 1;
      return mine;
    }
    // After the first meeting: every rank posted for the same call.
    void met() {
      group_.meet();
      const Post& mine = group_.posts_[static_cast<std::size_t>(rank_)];
      for (const Post& p : group_.posts_)
        if (p.kind != mine.kind || p.call != mine.call) fail("ranks in different collectives");
    }
    [[noreturn]] void fail(const char* what) const {
      std::fprintf(stderr, "ThreadRanks, rank %d: %s\n", rank_, what);
      std::abort();
    }
    ThreadRanks& group_;
    int rank_;
  };

  // A barrier (std::condition_variable's wait allocates nothing, so it counts nothing).
  void meet() {
    std::unique_lock<std::mutex> lock(mutex_);
    const std::uint64_t generation = generation_;
    if (++waiting_ == size_) {
      waiting_ = 0;
      ++generation_;
      woken_.notify_all();
      return;
    }
    woken_.wait(lock, [&] { return generation_ != generation; });
  }

  int size_;
  std::vector<Post> posts_;
  std::vector<std::shared_ptr<Rank>> ranks_;
  std::mutex mutex_;
  std::condition_variable woken_;
  int waiting_ = 0;
  std::uint64_t generation_ = 0;
};

}  // namespace pdsfem::testing

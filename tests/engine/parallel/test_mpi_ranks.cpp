// MpiRanks, the engine's collectives on MPI, under `mpirun -np N` (ctest runs 2 and 3): each
// call's values are what every rank sent, in rank order, and a repeated call allocates nothing of
// its own. Every operator new of this program is counted; after a first round of calls (where the
// buffers the caller and MpiRanks keep reach their size), later rounds of the same sizes must add
// none, and rounds whose gathers are smaller than before none either. Then gathers a little larger
// than any before, each after a small one (as a step's passing boundaries come and go), may grow
// the buffer only geometrically: once in 20 such rounds (a resize to the exact size, from the small
// gather's size, would reallocate in every one). MPI's own C allocations are not counted: what this
// guards is the C++ side, whose vectors a step would otherwise build and drop each call.
// Prints one line per rank; exits non-zero on any failure.
#include <mpi.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

#include "mpi_ranks.h"

namespace {
std::atomic<long long> g_allocations{0};
void* counted(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  void* p = std::malloc(size ? size : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t size) { return counted(size); }
void* operator new[](std::size_t size) { return counted(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

int failures = 0;

void check(bool ok, int rank, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "rank %d: %s\n", rank, what);
  ++failures;
}

// A value no other rank or slot sends: rank r's k-th value of round `round`.
double value_of(int rank, int k, int round) { return 1000.0 * rank + k + 0.25 * round; }

// One round: a halo exchange with both neighbours on a ring, a gather of `count(r)` values a rank,
// and a max. Checks every value received.
void round_of_calls(pdsfem::Ranks& ranks, int round, int scale, std::vector<int>& peers,
                    std::vector<std::vector<double>>& send, std::vector<std::vector<double>>& recv,
                    std::vector<double>& mine, std::vector<double>& all) {
  const int r = ranks.rank(), n = ranks.size();
  for (std::size_t i = 0; i < peers.size(); ++i)
    for (std::size_t k = 0; k < send[i].size(); ++k) send[i][k] = value_of(r, static_cast<int>(k), round);
  ranks.exchange(peers, send, recv);
  for (std::size_t i = 0; i < peers.size(); ++i)
    for (std::size_t k = 0; k < recv[i].size(); ++k)
      check(recv[i][k] == value_of(peers[i], static_cast<int>(k), round), r, "exchange: a wrong value");
  auto count = [scale](int q) { return static_cast<std::size_t>(scale * (q + 1)); };
  mine.resize(count(r));
  for (std::size_t k = 0; k < mine.size(); ++k) mine[k] = value_of(r, static_cast<int>(k), round);
  ranks.all_gather(mine, all);
  std::size_t at = 0;
  bool ok = true;
  for (int q = 0; q < n; ++q)
    for (std::size_t k = 0; k < count(q); ++k)
      ok = ok && at < all.size() && all[at++] == value_of(q, static_cast<int>(k), round);
  check(ok && at == all.size(), r, "all_gather: not every rank's values in rank order");
  check(ranks.all_max(r + 0.5 * round) == n - 1 + 0.5 * round, r, "all_max: not the largest");
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  long long first = 0, later = 0, smaller = 0, growing = 0;
  int rank = 0, size = 1;
  {
    pdsfem::cli::MpiRanks ranks(MPI_COMM_WORLD);
    rank = ranks.rank(), size = ranks.size();
    std::vector<int> peers;
    if (size > 1) peers.push_back((rank + 1) % size);
    if (size > 2) peers.push_back((rank + size - 1) % size);
    std::vector<std::vector<double>> send(peers.size(), std::vector<double>(300)), recv = send;
    std::vector<double> mine, all;
    mine.reserve(static_cast<std::size_t>(120 * size));  // the test's own list never grows
    long long before = g_allocations.load();
    round_of_calls(ranks, 0, 100, peers, send, recv, mine, all);
    first = g_allocations.load() - before;
    before = g_allocations.load();
    for (int round = 1; round <= 20; ++round) round_of_calls(ranks, round, 100, peers, send, recv, mine, all);
    later = g_allocations.load() - before;
    before = g_allocations.load();
    for (int round = 21; round <= 25; ++round) round_of_calls(ranks, round, 7, peers, send, recv, mine, all);
    smaller = g_allocations.load() - before;
    before = g_allocations.load();
    for (int k = 1; k <= 20; ++k) {
      round_of_calls(ranks, 25 + 2 * k - 1, 7, peers, send, recv, mine, all);
      round_of_calls(ranks, 25 + 2 * k, 100 + k, peers, send, recv, mine, all);
    }
    growing = g_allocations.load() - before;
  }
  check(first > 0, rank, "the first round allocated nothing: the counter counts nothing");
  check(later == 0, rank, "rounds of the first round's sizes allocated");
  check(smaller == 0, rank, "rounds of smaller gathers allocated");
  check(growing <= 1, rank, "gathers a little larger than any before, after small ones, grew the buffer each time");
  std::printf(
      "rank %d of %d: %lld allocations in the first round, %lld in the 20 after, %lld in 5 smaller, %lld in 20 "
      "growing; %s\n",
      rank, size, first, later, smaller, growing, failures ? "FAILED" : "ok");
  int failed = failures > 0, any = 0;
  MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return any ? 1 : 0;
}

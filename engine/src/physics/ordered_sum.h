// Sums that give the same bits for any thread count: fixed chunks summed in parallel, then the
// chunk sums added in chunk order.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace pdsfem::physics {

// The chunk length; parallel/distributed_sum.h splits the same chunks over ranks.
constexpr std::int64_t kOrderedSumChunk = 4096;

template <typename Term>
double ordered_sum(std::int64_t n, const Term& term) {
  constexpr std::int64_t kChunk = kOrderedSumChunk;
  const std::int64_t chunks = (n + kChunk - 1) / kChunk;
  // The calling thread's chunk sums, kept between calls: an energy sample allocates nothing. (So a
  // term must not call ordered_sum itself.)
  thread_local std::vector<double> scratch;
  if (static_cast<std::size_t>(chunks) > scratch.size()) scratch.resize(static_cast<std::size_t>(chunks));
  double* partial = scratch.data();
#pragma omp parallel for schedule(static) if (chunks > 4)
  for (std::int64_t c = 0; c < chunks; ++c) {
    double s = 0;
    const std::int64_t end = std::min(n, (c + 1) * kChunk);
    for (std::int64_t i = c * kChunk; i < end; ++i) s += term(i);
    partial[c] = s;
  }
  double total = 0;
  for (std::int64_t c = 0; c < chunks; ++c) total += partial[c];
  return total;
}

}  // namespace pdsfem::physics

#include "parallel/distributed_sum.h"

#include <algorithm>

namespace pdsfem::parallel {

DistributedSum::DistributedSum(std::int64_t terms, int rank, int size, const Holders& holders) : terms_(terms) {
  const std::int64_t chunks = (terms + kChunk - 1) / kChunk;
  // Who sums each chunk (-1: shared), and, per rank, what it sends: its chunks' sums, then the
  // terms it owns in shared chunks. Every rank derives every rank's list the same way.
  std::vector<int> summer(chunks, -1);
  std::vector<std::vector<std::int64_t>> chunks_of(size), terms_of(size);
  std::vector<int> h, common;
  for (std::int64_t c = 0; c < chunks; ++c) {
    const std::int64_t first = c * kChunk, end = std::min(terms, first + kChunk);
    holders(first, common);
    std::sort(common.begin(), common.end());
    for (std::int64_t i = first + 1; i < end && !common.empty(); ++i) {
      holders(i, h);
      std::sort(h.begin(), h.end());
      std::vector<int> both;
      std::set_intersection(common.begin(), common.end(), h.begin(), h.end(), std::back_inserter(both));
      common.swap(both);
    }
    if (!common.empty()) {
      summer[c] = common.front();
      chunks_of[common.front()].push_back(c);
      continue;
    }
    for (std::int64_t i = first; i < end; ++i) {
      holders(i, h);
      terms_of[h.front()].push_back(i);
    }
  }
  my_chunks_ = chunks_of[rank];
  my_terms_ = terms_of[rank];
  // The gathered vector is every rank's chunk sums then owned terms, in rank order.
  chunk_at_.assign(chunks, 0);
  std::vector<std::int64_t> position_of_term(terms, -1);
  std::int64_t at = 0;
  for (int r = 0; r < size; ++r) {
    for (std::int64_t c : chunks_of[r]) chunk_at_[c] = at++;
    for (std::int64_t i : terms_of[r]) position_of_term[i] = at++;
  }
  for (std::int64_t c = 0; c < chunks; ++c) {
    if (summer[c] >= 0) continue;
    chunk_at_[c] = -1 - static_cast<std::int64_t>(term_at_.size());
    for (std::int64_t i = c * kChunk, end = std::min(terms, (c + 1) * kChunk); i < end; ++i)
      term_at_.push_back(position_of_term[i]);
  }
}

double DistributedSum::total(const std::vector<double>& gathered) const {
  double total = 0;
  const std::int64_t chunks = static_cast<std::int64_t>(chunk_at_.size());
  for (std::int64_t c = 0; c < chunks; ++c) {
    if (chunk_at_[c] >= 0) {
      total += gathered[chunk_at_[c]];
      continue;
    }
    double s = 0;
    const std::int64_t first = -1 - chunk_at_[c];
    const std::int64_t count = std::min(terms_, (c + 1) * kChunk) - c * kChunk;
    for (std::int64_t k = 0; k < count; ++k) s += gathered[term_at_[first + k]];
    total += s;
  }
  return total;
}

}  // namespace pdsfem::parallel

// physics::ordered_sum's bits over terms spread across ranks. ordered_sum adds its terms in fixed
// chunks, then the chunk sums in chunk order. Here a chunk whose every term one rank holds is
// summed by the lowest such rank; a chunk no rank holds whole is summed, on every rank, from its
// terms, each sent by the one rank that owns it. Each rank sends its chunk sums and owned terms
// in one gather, and every rank adds the same numbers in the same order: ordered_sum's total.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "pdsfem/ranks.h"
#include "physics/ordered_sum.h"

namespace pdsfem::parallel {

class DistributedSum {
 public:
  // holders(i, out): the ranks that can evaluate term i, with owner(i), the one that sends it when
  // its chunk is shared, first.
  using Holders = std::function<void(std::int64_t, std::vector<int>&)>;
  DistributedSum(std::int64_t terms, int rank, int size, const Holders& holders);

  template <typename Term>
  double sum(Ranks& ranks, const Term& term) {
    std::vector<double>& mine = send_;
    mine.clear();
    for (std::int64_t c : my_chunks_) {
      double s = 0;
      for (std::int64_t i = c * kChunk, end = std::min(terms_, (c + 1) * kChunk); i < end; ++i) s += term(i);
      mine.push_back(s);
    }
    for (std::int64_t i : my_terms_) mine.push_back(term(i));
    ranks.all_gather(mine, gathered_);
    return total(gathered_);
  }

 private:
  static constexpr std::int64_t kChunk = physics::kOrderedSumChunk;
  double total(const std::vector<double>& gathered) const;

  std::int64_t terms_;
  std::vector<std::int64_t> my_chunks_, my_terms_;  // what this rank sends, in order
  // Where each chunk's sum, or each term of a shared chunk, lies in the gathered vector:
  // chunk_at_[c] >= 0 for a chunk summed by one rank; for a shared one, -1 - (its first term's
  // index into term_at_), whose entries follow its terms in order.
  std::vector<std::int64_t> chunk_at_, term_at_;
  std::vector<double> send_, gathered_;  // scratch, kept so that a sum allocates nothing
};

}  // namespace pdsfem::parallel

// Test and benchmark helper: a rank that is never asked to talk. Building a decomposition reads
// only rank() and size(), so every rank's lists can be built side by side in one process; any
// collective call is a bug in the set-up and throws.
#pragma once

#include <stdexcept>
#include <vector>

#include "pdsfem/ranks.h"

namespace pdsfem::testing {

class SilentRanks final : public Ranks {
 public:
  SilentRanks(int rank, int size) : rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void exchange(const std::vector<int>&, const std::vector<std::vector<double>>&,
                std::vector<std::vector<double>>&) override {
    throw std::logic_error("a decomposition's set-up talked");
  }
  void all_gather(std::span<const double>, std::vector<double>&) override {
    throw std::logic_error("a decomposition's set-up talked");
  }
  double all_max(double) override { throw std::logic_error("a decomposition's set-up talked"); }

 private:
  int rank_, size_;
};

}  // namespace pdsfem::testing

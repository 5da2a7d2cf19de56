// pdsfem::Ranks on MPI: the engine's collective operations over a communicator of its own (a
// duplicate of the one given, so that no message of the engine's meets anyone else's).
#pragma once

#include <mpi.h>

#include <vector>

#include "pdsfem/ranks.h"

namespace pdsfem::cli {

class MpiRanks final : public Ranks {
 public:
  explicit MpiRanks(MPI_Comm comm);
  ~MpiRanks() override;
  MpiRanks(const MpiRanks&) = delete;
  MpiRanks& operator=(const MpiRanks&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void exchange(const std::vector<int>& peers, const std::vector<std::vector<double>>& send,
                std::vector<std::vector<double>>& recv) override;
  void all_gather(std::span<const double> mine, std::vector<double>& all) override;
  double all_max(double value) override;

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  // Kept from call to call, so that the collectives of a step allocate nothing.
  std::vector<int> counts_, offsets_;
  std::vector<MPI_Request> requests_;
};

}  // namespace pdsfem::cli

// pdsfem::Ranks on MPI: the engine's collective operations over a communicator of its own (a
// duplicate of the one given, so that no message of the engine's meets anyone else's).
#pragma once

#include <mpi.h>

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
  std::vector<double> all_gather(const std::vector<double>& mine) override;
  double all_max(double value) override;

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
};

}  // namespace pdsfem::cli

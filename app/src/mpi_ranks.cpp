#include "mpi_ranks.h"

#include <cstdint>
#include <stdexcept>

#include "pdsfem/scratch.h"

namespace pdsfem::cli {
namespace {

constexpr int kHaloTag = 17;

int count_of(std::size_t n) {
  if (n > static_cast<std::size_t>(INT32_MAX)) throw std::length_error("an MPI message of over 2^31 doubles");
  return static_cast<int>(n);
}

}  // namespace

MpiRanks::MpiRanks(MPI_Comm comm) {
  MPI_Comm_dup(comm, &comm_);
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  counts_.resize(static_cast<std::size_t>(size_));
  offsets_.resize(static_cast<std::size_t>(size_) + 1);
}

MpiRanks::~MpiRanks() { MPI_Comm_free(&comm_); }

void MpiRanks::exchange(const std::vector<int>& peers, const std::vector<std::vector<double>>& send,
                        std::vector<std::vector<double>>& recv) {
  requests_.resize(2 * peers.size());
  for (std::size_t i = 0; i < peers.size(); ++i)
    MPI_Irecv(recv[i].data(), count_of(recv[i].size()), MPI_DOUBLE, peers[i], kHaloTag, comm_, &requests_[2 * i]);
  for (std::size_t i = 0; i < peers.size(); ++i)
    MPI_Isend(send[i].data(), count_of(send[i].size()), MPI_DOUBLE, peers[i], kHaloTag, comm_,
              &requests_[2 * i + 1]);
  MPI_Waitall(count_of(requests_.size()), requests_.data(), MPI_STATUSES_IGNORE);
}

void MpiRanks::all_gather(std::span<const double> mine, std::vector<double>& all) {
  int count = count_of(mine.size());
  MPI_Allgather(&count, 1, MPI_INT, counts_.data(), 1, MPI_INT, comm_);
  offsets_[0] = 0;
  for (int r = 0; r < size_; ++r) {
    if (static_cast<std::int64_t>(offsets_[r]) + counts_[r] > INT32_MAX)
      throw std::length_error("a gather of over 2^31 doubles");
    offsets_[r + 1] = offsets_[r] + counts_[r];
  }
  resize_scratch(all, static_cast<std::size_t>(offsets_[size_]));
  MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts_.data(), offsets_.data(), MPI_DOUBLE, comm_);
}

double MpiRanks::all_max(double value) {
  double out = value;
  MPI_Allreduce(&value, &out, 1, MPI_DOUBLE, MPI_MAX, comm_);
  return out;
}

}  // namespace pdsfem::cli

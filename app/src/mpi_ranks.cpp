#include "mpi_ranks.h"

#include <cstdint>
#include <stdexcept>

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
}

MpiRanks::~MpiRanks() { MPI_Comm_free(&comm_); }

void MpiRanks::exchange(const std::vector<int>& peers, const std::vector<std::vector<double>>& send,
                        std::vector<std::vector<double>>& recv) {
  std::vector<MPI_Request> requests(2 * peers.size());
  for (std::size_t i = 0; i < peers.size(); ++i)
    MPI_Irecv(recv[i].data(), count_of(recv[i].size()), MPI_DOUBLE, peers[i], kHaloTag, comm_, &requests[2 * i]);
  for (std::size_t i = 0; i < peers.size(); ++i)
    MPI_Isend(send[i].data(), count_of(send[i].size()), MPI_DOUBLE, peers[i], kHaloTag, comm_,
              &requests[2 * i + 1]);
  MPI_Waitall(count_of(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
}

std::vector<double> MpiRanks::all_gather(const std::vector<double>& mine) {
  int count = count_of(mine.size());
  std::vector<int> counts(size_), offsets(size_ + 1, 0);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
  for (int r = 0; r < size_; ++r) {
    if (static_cast<std::int64_t>(offsets[r]) + counts[r] > INT32_MAX)
      throw std::length_error("a gather of over 2^31 doubles");
    offsets[r + 1] = offsets[r] + counts[r];
  }
  std::vector<double> all(offsets[size_]);
  MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, comm_);
  return all;
}

double MpiRanks::all_max(double value) {
  double out = value;
  MPI_Allreduce(&value, &out, 1, MPI_DOUBLE, MPI_MAX, comm_);
  return out;
}

}  // namespace pdsfem::cli

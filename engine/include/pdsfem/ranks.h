// The processes of a run split over several ranks (MPI, or anything else that can move bytes): the
// few collective operations the engine's decomposition needs, behind an interface so that the
// engine library itself needs no MPI. `pdsfem-mpi` (app/src/mpi_ranks.cpp) implements it on MPI.
//
// Every call is collective: all ranks make the same calls in the same order.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace pdsfem {

class Ranks {
 public:
  virtual ~Ranks() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;

  // Sends send[i] to peers[i] and receives recv[i] from peers[i], whose sizes both sides know
  // already (recv[i] is sized by the caller). Only the ranks named talk; peers may be empty.
  virtual void exchange(const std::vector<int>& peers, const std::vector<std::vector<double>>& send,
                        std::vector<std::vector<double>>& recv) = 0;
  // Every rank's `mine`, concatenated in rank order, into `all` on every rank; `all` ends with the
  // total's size. `all` is the caller's, kept from call to call, so that a step's gathers allocate
  // only where one outgrows it (an implementation sizes it with resize_scratch, pdsfem/scratch.h).
  // `mine` must not lie in `all`'s storage (MPI forbids overlapping send and receive buffers).
  virtual void all_gather(std::span<const double> mine, std::vector<double>& all) = 0;
  // The largest of every rank's value, on every rank (exact: a max does not round).
  virtual double all_max(double value) = 0;
};

}  // namespace pdsfem

// A run split over ranks (docs/parallel.md). Node ids follow a space-filling curve, so each rank
// owns one contiguous range of them, cut where the tets are shared out evenly (each tet counted at
// its lowest node). A rank sweeps every tet that touches one of its nodes, in the block schedule's
// order: tets on a cut are swept by each rank they touch, and each owned node gets its forces in
// the order the whole sweep gives them, so its bits. It advances its own nodes only; after each
// drift the ghosts (other ranks' nodes of its tets) get their displacements from their owners.
//
// The set-up is replicated: every rank builds the whole mesh and model and derives every list here
// from them without talking. A rank's arrays are full length; what it does not own holds its
// ghosts' current displacements and stale values elsewhere until gather() makes them whole.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "model/model.h"
#include "parallel/distributed_sum.h"
#include "pdsfem/ranks.h"

namespace pdsfem::parallel {

// Where the nodes are cut: rank r owns [begin[r], begin[r + 1]).
std::vector<std::int64_t> node_ranges(const model::Model& m, int ranks);

class Decomposition {
 public:
  Decomposition(const model::Model& m, Ranks& ranks);

  int rank() const { return rank_; }
  int size() const { return size_; }
  std::int64_t node_begin() const { return range_[rank_]; }
  std::int64_t node_end() const { return range_[rank_ + 1]; }
  int owner(std::int64_t node) const;
  const std::vector<std::int64_t>& ranges() const { return range_; }  // rank r owns [ranges()[r], ranges()[r + 1])
  const model::ScheduleSubset& work() const { return work_; }
  std::int64_t ghost_nodes() const;
  std::int64_t swept_tets() const { return swept_tets_; }
  // The ranks this one trades ghosts with, and per peer the nodes it sends and receives (sorted).
  const std::vector<int>& peers() const { return peers_; }
  const std::vector<std::int32_t>& sent_to(std::size_t peer) const { return send_nodes_[peer]; }
  const std::vector<std::int32_t>& received_from(std::size_t peer) const { return recv_nodes_[peer]; }

  // Ghosts' displacements (3 a node) from their owners.
  void exchange_ghosts(double* u);
  // Every rank's own nodes' values (`per_node` a node) into everyone's full-length array.
  void gather(std::vector<double>& values, int per_node);
  // Every rank's `mine` (nodes it owns, sorted) with their u and v, to every rank: returns all of
  // them in node order (the ranges are in rank order) and writes their u and v into the arrays.
  // Counted as the contact's traffic; the fracture stage's cascade needs u alone (v untouched).
  enum class Purpose { kContact, kFracture };
  // The list returned is this object's, valid until the next share.
  const std::vector<std::int32_t>& share(const std::vector<std::int32_t>& mine, double* u, double* v,
                                         Purpose purpose = Purpose::kContact);
  // Every rank's `mine`, concatenated in rank order into `all` (the fracture stage's passing
  // boundaries and closed faces' gaps), counted as the fracture stage's traffic.
  void fracture_gather(std::span<const double> mine, std::vector<double>& all);
  // ordered_sum's total of a term a node (or a tet) that this rank can evaluate for its own nodes
  // (for the tets it sweeps), with the whole run's bits (distributed_sum.h).
  template <typename Term>
  double sum_over_nodes(const Term& term) {
    return node_sum_.sum(ranks_, term);
  }
  template <typename Term>
  double sum_over_tets(const Term& term) {
    return tet_sum_.sum(ranks_, term);
  }
  // The largest of every rank's value (an exact, rank-independent reduction).
  double max(double value) { return ranks_.all_max(value); }

  // What went over the wire, in doubles, since the start (for the scaling benchmark).
  struct Traffic {
    std::int64_t halo_exchanges = 0, halo_doubles_sent = 0;
    std::int64_t gathers = 0, gather_doubles_sent = 0;
    std::int64_t shares = 0, share_doubles_sent = 0;
    std::int64_t fracture_exchanges = 0, fracture_doubles_sent = 0;
    double halo_seconds = 0, gather_seconds = 0, share_seconds = 0, fracture_seconds = 0;
  };
  const Traffic& traffic() const { return traffic_; }

 private:
  Ranks& ranks_;
  int rank_, size_;
  std::vector<std::int64_t> range_;
  DistributedSum node_sum_, tet_sum_;
  model::ScheduleSubset work_;
  std::int64_t swept_tets_ = 0;
  std::vector<int> peers_;
  std::vector<std::vector<std::int32_t>> send_nodes_, recv_nodes_;  // per peer, sorted
  std::vector<std::vector<double>> send_buffer_, recv_buffer_;
  // The gathers' and shares' scratch, kept so that a step allocates only where one outgrows it.
  // gathered_ keeps the capacity of the largest gather, the whole u (3 doubles a node) once the
  // state has been gathered for a checkpoint or the end.
  std::vector<double> gathered_, share_packed_;
  std::vector<std::int32_t> shared_;
  Traffic traffic_;
};

}  // namespace pdsfem::parallel

#include "parallel/decomposition.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <stdexcept>

#include "model/node_owner.h"

namespace pdsfem::parallel {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::int32_t lowest_node(const std::array<std::int32_t, 4>& t) { return std::min({t[0], t[1], t[2], t[3]}); }

}  // namespace

std::vector<std::int64_t> node_ranges(const model::Model& m, int ranks) {
  if (ranks < 1 || ranks > m.nodes) throw std::invalid_argument("more ranks than nodes");
  // The sweep's work is per tet: count each tet at its lowest node and cut the running count
  // into equal parts.
  std::vector<std::int64_t> tets_at(m.nodes + 1, 0);
  for (const auto& t : m.tets) ++tets_at[lowest_node(t) + 1];
  for (std::int64_t n = 0; n < m.nodes; ++n) tets_at[n + 1] += tets_at[n];
  const auto total = static_cast<double>(m.tets.size());
  std::vector<std::int64_t> begin(ranks + 1, m.nodes);
  begin[0] = 0;
  for (int r = 1; r < ranks; ++r) {
    const double target = total * r / ranks;
    auto it = std::lower_bound(tets_at.begin(), tets_at.end(), target);
    // At least one node a rank, whatever the counts.
    begin[r] = std::clamp<std::int64_t>(it - tets_at.begin(), begin[r - 1] + 1, m.nodes - (ranks - r));
  }
  return begin;
}

Decomposition::Decomposition(const model::Model& m, Ranks& ranks)
    : ranks_(ranks),
      rank_(ranks.rank()),
      size_(ranks.size()),
      range_(node_ranges(m, ranks.size())),
      // A node's term is its owner's; a tet's, every rank that sweeps it, its lowest node's first.
      node_sum_(m.nodes, rank_, size_, [this](std::int64_t n, std::vector<int>& h) { h.assign(1, owner(n)); }),
      tet_sum_(static_cast<std::int64_t>(m.tets.size()), rank_, size_, [this, &m](std::int64_t t, std::vector<int>& h) {
        const auto& tet = m.tets[t];
        h.assign(1, owner(lowest_node(tet)));
        for (std::int32_t n : tet)
          if (std::find(h.begin(), h.end(), owner(n)) == h.end()) h.push_back(owner(n));
      }) {
  const std::int64_t lo = node_begin(), hi = node_end();
  auto mine = [&](std::int64_t n) { return n >= lo && n < hi; };
  auto touches_mine = [&](const std::array<std::int32_t, 4>& t) {
    return mine(t[0]) || mine(t[1]) || mine(t[2]) || mine(t[3]);
  };

  // The tets to sweep, in the schedule's order, as runs within its blocks.
  work_.level_block_run_begin.resize(m.schedule.level_block_begin.size());
  for (std::size_t l = 0; l < m.schedule.level_block_begin.size(); ++l) {
    const auto& begins = m.schedule.level_block_begin[l];
    auto& run_begin = work_.level_block_run_begin[l];
    run_begin.push_back(static_cast<std::int64_t>(work_.runs.size()));
    for (std::size_t b = 0; b + 1 < begins.size(); ++b) {
      const std::size_t runs_before = work_.runs.size();
      for (std::int64_t t = begins[b]; t < begins[b + 1]; ++t) {
        if (!touches_mine(m.tets[t])) continue;
        ++swept_tets_;
        if (work_.runs.size() > runs_before && work_.runs.back()[1] == t)
          work_.runs.back()[1] = t + 1;
        else
          work_.runs.push_back({t, t + 1});
      }
      // Blocks with none of this rank's tets are left out.
      if (work_.runs.size() > runs_before) run_begin.push_back(static_cast<std::int64_t>(work_.runs.size()));
    }
  }

  // The halo: over every tet this rank sweeps, each other rank owning one of its nodes sends
  // those nodes and receives this rank's nodes of it. Both sides see the same tets, so what one
  // sends is what the other expects.
  std::map<int, std::vector<std::int32_t>> send, recv;
  for (const auto& run : work_.runs)
    for (std::int64_t t = run[0]; t < run[1]; ++t) {
      const auto& tet = m.tets[t];
      for (int a = 0; a < 4; ++a) {
        if (mine(tet[a])) continue;
        const int q = owner(tet[a]);
        recv[q].push_back(tet[a]);
        for (int b = 0; b < 4; ++b)
          if (mine(tet[b])) send[q].push_back(tet[b]);
      }
    }
  for (auto* lists : {&send, &recv})
    for (auto& [q, nodes] : *lists) {
      std::sort(nodes.begin(), nodes.end());
      nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    }
  for (auto& [q, nodes] : recv) {
    peers_.push_back(q);
    recv_nodes_.push_back(std::move(nodes));
    send_nodes_.push_back(std::move(send[q]));
  }
  for (std::size_t i = 0; i < peers_.size(); ++i) {
    send_buffer_.emplace_back(3 * send_nodes_[i].size());
    recv_buffer_.emplace_back(3 * recv_nodes_[i].size());
  }

  // The nodes the sweep writes: its own range and its ghosts, as runs.
  std::vector<std::int32_t> ghosts;
  for (const auto& nodes : recv_nodes_) ghosts.insert(ghosts.end(), nodes.begin(), nodes.end());
  std::sort(ghosts.begin(), ghosts.end());
  auto add_node_run = [&](std::int64_t first, std::int64_t end) {
    if (!work_.node_runs.empty() && work_.node_runs.back()[1] == first)
      work_.node_runs.back()[1] = end;
    else
      work_.node_runs.push_back({first, end});
  };
  bool own_added = false;
  for (std::int32_t g : ghosts) {
    if (!own_added && g > lo) add_node_run(lo, hi), own_added = true;
    add_node_run(g, g + 1);
  }
  if (!own_added) add_node_run(lo, hi);
}

int Decomposition::owner(std::int64_t node) const { return model::owner_of(range_, node); }

std::int64_t Decomposition::ghost_nodes() const {
  std::int64_t n = 0;
  for (const auto& nodes : recv_nodes_) n += static_cast<std::int64_t>(nodes.size());
  return n;
}

void Decomposition::exchange_ghosts(double* u) {
  const auto t0 = Clock::now();
  for (std::size_t i = 0; i < peers_.size(); ++i) {
    double* out = send_buffer_[i].data();
    for (std::int32_t n : send_nodes_[i])
      for (int k = 0; k < 3; ++k) *out++ = u[3 * n + k];
    traffic_.halo_doubles_sent += static_cast<std::int64_t>(send_buffer_[i].size());
  }
  ranks_.exchange(peers_, send_buffer_, recv_buffer_);
  for (std::size_t i = 0; i < peers_.size(); ++i) {
    const double* in = recv_buffer_[i].data();
    for (std::int32_t n : recv_nodes_[i])
      for (int k = 0; k < 3; ++k) u[3 * n + k] = *in++;
  }
  ++traffic_.halo_exchanges;
  traffic_.halo_seconds += seconds_since(t0);
}

void Decomposition::gather(std::vector<double>& values, int per_node) {
  const auto t0 = Clock::now();
  const std::span<const double> mine(values.data() + per_node * node_begin(),
                                     static_cast<std::size_t>(per_node * (node_end() - node_begin())));
  traffic_.gather_doubles_sent += static_cast<std::int64_t>(mine.size());
  // The ranges are contiguous and in rank order, so the concatenation is the whole array. Gathered
  // beside it (a gather's send and receive buffers may not overlap), then copied into the array's
  // own storage: callers hold pointers into it.
  ranks_.all_gather(mine, gathered_);
  std::copy(gathered_.begin(), gathered_.end(), values.begin());
  ++traffic_.gathers;
  traffic_.gather_seconds += seconds_since(t0);
}

void Decomposition::fracture_gather(std::span<const double> mine, std::vector<double>& all) {
  const auto t0 = Clock::now();
  traffic_.fracture_doubles_sent += static_cast<std::int64_t>(mine.size());
  ranks_.all_gather(mine, all);
  ++traffic_.fracture_exchanges;
  traffic_.fracture_seconds += seconds_since(t0);
}

const std::vector<std::int32_t>& Decomposition::share(const std::vector<std::int32_t>& mine, double* u, double* v,
                                                      Purpose purpose) {
  const auto t0 = Clock::now();
  const bool contact = purpose == Purpose::kContact;
  std::int64_t& calls = contact ? traffic_.shares : traffic_.fracture_exchanges;
  std::int64_t& sent = contact ? traffic_.share_doubles_sent : traffic_.fracture_doubles_sent;
  double& seconds = contact ? traffic_.share_seconds : traffic_.fracture_seconds;
  std::vector<double>& packed = share_packed_;
  packed.clear();
  for (std::int32_t n : mine) {
    packed.push_back(static_cast<double>(n));  // exact: ids are below 2^31
    for (int k = 0; k < 3; ++k) packed.push_back(u[3 * n + k]);
    if (contact)
      for (int k = 0; k < 3; ++k) packed.push_back(v[3 * n + k]);
  }
  sent += static_cast<std::int64_t>(packed.size());
  std::vector<double>& all = gathered_;
  ranks_.all_gather(packed, all);
  std::vector<std::int32_t>& nodes = shared_;
  nodes.clear();
  for (const double* in = all.data(); in < all.data() + all.size();) {
    const auto n = static_cast<std::int32_t>(*in++);
    for (int k = 0; k < 3; ++k) u[3 * n + k] = *in++;
    if (contact)
      for (int k = 0; k < 3; ++k) v[3 * n + k] = *in++;
    nodes.push_back(n);
  }
  ++calls;
  seconds += seconds_since(t0);
  return nodes;
}

}  // namespace pdsfem::parallel

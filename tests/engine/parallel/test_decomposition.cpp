// The decomposition's promises, checked for every rank of 1 to 4 in one process (its set-up does not
// talk, so each rank's lists can be built side by side): the cuts cover the nodes once; each rank
// sweeps exactly the tets that touch its nodes; its sweep leaves the whole sweep's bits on every
// node it owns; and what one rank sends a peer is what that peer expects.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <random>
#include <stdexcept>

#include "engine/parallel/silent_ranks.h"
#include "engine/parallel_paths.h"
#include "parallel/decomposition.h"
#include "physics/elastic_force.h"

namespace pdsfem {
namespace {

const model::Model& plate() {
  static const model::Model m = [] {
    Scene s = testing::parallel_elastic_scene();
    s.mesh.fine_spacing = s.mesh.coarse_spacing = 2e-6;  // about 5,000 nodes
    Result<Mesh> mesh = build_mesh(s);
    if (!mesh) throw std::runtime_error(mesh.status().to_string());
    return model::build_model(s, *mesh);
  }();
  return m;
}

std::vector<double> random_displacements(const model::Model& m) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> d(-1e-8, 1e-8);
  std::vector<double> u(3 * m.nodes);
  for (double& x : u) x = d(rng);
  return u;
}

TEST(Decomposition, CutsCoverEveryNodeOnceAndShareTheTetsOut) {
  const model::Model& m = plate();
  for (int size = 1; size <= 4; ++size) {
    const std::vector<std::int64_t> begin = parallel::node_ranges(m, size);
    ASSERT_EQ(begin.size(), static_cast<std::size_t>(size + 1));
    EXPECT_EQ(begin.front(), 0);
    EXPECT_EQ(begin.back(), m.nodes);
    for (int r = 0; r < size; ++r) EXPECT_LT(begin[r], begin[r + 1]);
    // Tets counted at their lowest node: each rank's count is within 5% of an equal share.
    std::vector<std::int64_t> count(size, 0);
    for (const auto& t : m.tets) {
      const std::int32_t lowest = std::min({t[0], t[1], t[2], t[3]});
      ++count[std::upper_bound(begin.begin(), begin.end(), lowest) - begin.begin() - 1];
    }
    for (int r = 0; r < size; ++r)
      EXPECT_NEAR(static_cast<double>(count[r]), static_cast<double>(m.tets.size()) / size, 0.05 * m.tets.size() / size)
          << size << " ranks, rank " << r;
  }
  EXPECT_THROW(parallel::node_ranges(m, static_cast<int>(m.nodes) + 1), std::invalid_argument);
}

TEST(Decomposition, EachRankSweepsTheTetsTouchingItsNodesAndOwnsTheWholeSweepsBits) {
  const model::Model& m = plate();
  const std::vector<double> u = random_displacements(m);
  std::vector<double> whole(3 * m.nodes);
  physics::elastic_forces(m, u.data(), whole.data());
  for (int size = 1; size <= 4; ++size)
    for (int rank = 0; rank < size; ++rank) {
      testing::SilentRanks ranks(rank, size);
      parallel::Decomposition d(m, ranks);
      const std::int64_t lo = d.node_begin(), hi = d.node_end();
      std::vector<char> swept(m.tets.size(), 0);
      for (const auto& run : d.work().runs)
        for (std::int64_t t = run[0]; t < run[1]; ++t) ++swept[t];
      std::int64_t touching = 0;
      for (std::size_t t = 0; t < m.tets.size(); ++t) {
        bool touches = false;
        for (std::int32_t n : m.tets[t]) touches |= n >= lo && n < hi;
        touching += touches;
        ASSERT_EQ(swept[t], touches ? 1 : 0) << size << " ranks, rank " << rank << ", tet " << t;
      }
      EXPECT_EQ(d.swept_tets(), touching);
      // Stale values everywhere else: the part's sweep must overwrite what it owns.
      std::vector<double> f(3 * m.nodes, 12345.0);
      physics::elastic_forces_of(m, d.work(), u.data(), f.data());
      EXPECT_EQ(std::memcmp(f.data() + 3 * lo, whole.data() + 3 * lo, 3 * (hi - lo) * sizeof(double)), 0)
          << size << " ranks, rank " << rank;
    }
}

TEST(Decomposition, WhatARankSendsIsWhatItsPeerExpects) {
  const model::Model& m = plate();
  for (int size = 2; size <= 4; ++size) {
    std::vector<std::unique_ptr<testing::SilentRanks>> ranks;
    std::vector<std::unique_ptr<parallel::Decomposition>> parts;
    for (int r = 0; r < size; ++r) {
      ranks.push_back(std::make_unique<testing::SilentRanks>(r, size));
      parts.push_back(std::make_unique<parallel::Decomposition>(m, *ranks.back()));
    }
    for (int r = 0; r < size; ++r) {
      const parallel::Decomposition& d = *parts[r];
      EXPECT_FALSE(d.peers().empty()) << "rank " << r << " of " << size << " has no cut";
      std::vector<char> known(m.nodes, 0);
      for (std::int64_t n = d.node_begin(); n < d.node_end(); ++n) known[n] = 1;
      for (std::size_t i = 0; i < d.peers().size(); ++i) {
        const int q = d.peers()[i];
        const parallel::Decomposition& p = *parts[q];
        const auto at = std::find(p.peers().begin(), p.peers().end(), r);
        ASSERT_NE(at, p.peers().end()) << "rank " << q << " does not trade with " << r;
        const std::size_t j = at - p.peers().begin();
        EXPECT_EQ(d.received_from(i), p.sent_to(j)) << r << " from " << q;
        EXPECT_EQ(d.sent_to(i), p.received_from(j)) << r << " to " << q;
        for (std::int32_t n : d.received_from(i)) {
          EXPECT_EQ(d.owner(n), q);
          known[n] = 1;
        }
      }
      // Every node of every tet the rank sweeps is its own or a ghost it receives.
      for (const auto& run : d.work().runs)
        for (std::int64_t t = run[0]; t < run[1]; ++t)
          for (std::int32_t n : m.tets[t]) ASSERT_TRUE(known[n]) << "rank " << r << ", tet " << t << ", node " << n;
    }
  }
}

}  // namespace
}  // namespace pdsfem

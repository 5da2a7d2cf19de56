// What each rank of a decomposed run would hold and send, for 2 to 64 ranks, measured on a real
// mesh without running it: the decomposition's set-up does not talk, so every rank's lists are
// built here in one process (docs/parallel.md, "Scaling past this machine"). Prints per rank count
// the owned and ghost nodes (largest and mean), the peers, the halo bytes a drift sends, the tets
// swept twice or more on cuts, and the imbalance of the swept tets.
//
// usage: bench_decomposition [--spacing S] [--size X Y Z] [--ranks 2,4,...]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/machine.h"
#include "engine/parallel/silent_ranks.h"
#include "model/model.h"
#include "parallel/decomposition.h"
#include "pdsfem/mesh.h"
#include "pdsfem/scene.h"

int main(int argc, char** argv) {
  pdsfem::Scene s;
  s.name = "bench-decomposition";
  s.plate.size = {80e-6, 60e-6, 60e-6};
  s.mesh.fine_spacing = s.mesh.coarse_spacing = 1.2e-6;
  s.impactor.edge_distance = 20e-6;
  std::vector<int> rank_counts = {2, 4, 8, 16, 32, 64};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--spacing") && i + 1 < argc) {
      s.mesh.fine_spacing = s.mesh.coarse_spacing = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--size") && i + 3 < argc) {
      for (int k = 0; k < 3; ++k) s.plate.size[k] = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--ranks") && i + 1 < argc) {
      rank_counts.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) rank_counts.push_back(std::atoi(item.c_str()));
    } else {
      std::fprintf(stderr, "usage: bench_decomposition [--spacing S] [--size X Y Z] [--ranks 2,4,...]\n");
      return 2;
    }
  }
  pdsfem::Result<pdsfem::Mesh> mesh = pdsfem::build_mesh(s);
  if (!mesh) {
    std::fprintf(stderr, "%s\n", mesh.status().to_string().c_str());
    return 1;
  }
  const pdsfem::model::Model m = pdsfem::model::build_model(s, *mesh);
  std::printf("machine: %s, %u cores\n", pdsfem::bench::cpu_model().c_str(), pdsfem::bench::cores());
  std::printf("mesh: %lld nodes, %zu tets (plate %.0f x %.0f x %.0f um, spacing %.2f um)\n",
              static_cast<long long>(m.nodes), m.tets.size(), s.plate.size[0] * 1e6, s.plate.size[1] * 1e6,
              s.plate.size[2] * 1e6, s.mesh.fine_spacing * 1e6);
  std::printf("%6s %12s %12s %11s %10s %9s %14s %14s %12s\n", "ranks", "owned mean", "ghosts max", "ghosts mean",
              "ghost/own", "peers max", "halo B/drift", "extra sweeps", "imbalance");
  for (int size : rank_counts) {
    if (size > m.nodes) continue;
    std::int64_t ghost_max = 0, ghost_sum = 0, swept_sum = 0, swept_max = 0;
    std::size_t peers_max = 0;
    double ratio_max = 0;
    for (int r = 0; r < size; ++r) {
      pdsfem::testing::SilentRanks ranks(r, size);
      pdsfem::parallel::Decomposition d(m, ranks);
      const std::int64_t owned = d.node_end() - d.node_begin();
      ghost_max = std::max(ghost_max, d.ghost_nodes());
      ghost_sum += d.ghost_nodes();
      ratio_max = std::max(ratio_max, static_cast<double>(d.ghost_nodes()) / static_cast<double>(owned));
      swept_sum += d.swept_tets();
      swept_max = std::max(swept_max, d.swept_tets());
      peers_max = std::max(peers_max, d.peers().size());
    }
    const double mean_swept = static_cast<double>(swept_sum) / size;
    // A drift sends each ghost's three displacements once, from its owner: 24 bytes a ghost.
    std::printf("%6d %12.0f %12lld %11.0f %10.3f %9zu %14.0f %13.1f%% %11.1f%%\n", size,
                static_cast<double>(m.nodes) / size, static_cast<long long>(ghost_max),
                static_cast<double>(ghost_sum) / size, ratio_max, peers_max,
                24.0 * static_cast<double>(ghost_sum) / size,
                100.0 * static_cast<double>(swept_sum - static_cast<std::int64_t>(m.tets.size())) / m.tets.size(),
                100.0 * (static_cast<double>(swept_max) / mean_swept - 1));
  }
  return 0;
}

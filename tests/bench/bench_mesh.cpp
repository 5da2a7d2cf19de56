// Meshing time per million nodes, split into points, Delaunay (with the sliver repair) and
// renumbering, for about 100k and 1M nodes: the test scene of tests/engine/mesh with its spacings
// scaled to the node count. Median of 3 runs; prints the machine. Target: 1M nodes in under 15 s
// on a 2-core machine. Build in Release; run `bench_mesh [nodes...]`.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/machine.h"
#include "engine/mesh/mesh_test_scenes.h"
#include "pdsfem/mesh.h"

namespace {

using pdsfem::bench::cpu_model;
using pdsfem::bench::median;

// The test scene with spacings scaled so that estimate_node_count is about `nodes`.
pdsfem::Scene scene_for(double nodes) {
  pdsfem::Scene base = pdsfem::testing::small_mesh_scene();
  double factor = std::cbrt(pdsfem::estimate_node_count(base) / nodes);
  return pdsfem::testing::scaled_mesh_scene(base, factor);
}

void bench(double target) {
  pdsfem::Scene scene = scene_for(target);
  std::vector<double> points, delaunay, renumber, total;
  pdsfem::MeshStats stats;
  for (int run = 0; run < 3; ++run) {
    auto t0 = std::chrono::steady_clock::now();
    pdsfem::Result<pdsfem::Mesh> mesh = pdsfem::build_mesh(scene, &stats);
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!mesh) {
      std::printf("  failed: %s\n", mesh.status().to_string().c_str());
      return;
    }
    points.push_back(stats.seconds_points);
    delaunay.push_back(stats.seconds_delaunay);
    renumber.push_back(stats.seconds_renumber);
    total.push_back(seconds);
  }
  const double mega = static_cast<double>(stats.nodes) / 1e6;
  std::printf("target %.0f: nodes %lld (estimate %.0f), tets %lld, repaired %lld, frozen %lld\n", target,
              static_cast<long long>(stats.nodes), stats.estimated_nodes, static_cast<long long>(stats.tets),
              static_cast<long long>(stats.repaired_nodes), static_cast<long long>(stats.frozen_nodes));
  std::printf("  median s: points %.3f  delaunay+repair %.3f  renumber %.3f  total build_mesh %.3f\n", median(points),
              median(delaunay), median(renumber), median(total));
  std::printf("  s per million nodes: points %.3f  delaunay+repair %.3f  renumber %.3f  total %.3f\n",
              median(points) / mega, median(delaunay) / mega, median(renumber) / mega, median(total) / mega);
  std::printf(
      "  quality: min dihedral %.2f deg, max dihedral %.2f deg, min radius ratio %.3f, "
      "max frequency factor %.3f, dt_ratio %.3f, slivers %lld\n",
      stats.quality.min_dihedral_deg, stats.quality.max_dihedral_deg, stats.quality.min_radius_ratio,
      stats.quality.max_frequency_factor, stats.quality.dt_ratio, static_cast<long long>(stats.quality.slivers));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::printf("bench_mesh: nproc %u, cpu %s\n", std::thread::hardware_concurrency(), cpu_model().c_str());
  std::vector<double> targets = {1e5, 1e6};
  if (argc > 1) {
    targets.clear();
    for (int i = 1; i < argc; ++i) targets.push_back(std::atof(argv[i]));
  }
  for (double t : targets) bench(t);
  return 0;
}

// The benchmarks' common scenes. graded_scene_with_nodes: the 25 um sphere on the study's
// 150 x 150 x 60 um plate, graded from a fine spacing chosen (by bisection on
// estimate_node_count) to give about `nodes` nodes.
#pragma once

#include <cmath>
#include <cstdint>

#include "pdsfem/mesh.h"

namespace pdsfem::bench {

inline Scene graded_scene_with_nodes(double nodes) {
  Scene s;
  s.plate.size = {150e-6, 150e-6, 60e-6};
  s.mesh.max_nodes = 1e9;
  double lo = 0.05e-6, hi = 20e-6;
  for (int i = 0; i < 60; ++i) {
    double mid = std::sqrt(lo * hi);
    s.mesh.fine_spacing = mid;
    s.mesh.coarse_spacing = 8 * mid;
    s.mesh.fine_radius = 15e-6;
    (estimate_node_count(s) > nodes ? lo : hi) = mid;
  }
  return s;
}

// The stability benchmarks' mesh: a 30 um cube at 2 um with the point set's jitter (0.15 is the
// default; 3,925 nodes at seed 1).
inline Scene jittered_cube_scene(double jitter, std::uint64_t seed) {
  Scene s;
  s.plate.size = {30e-6, 30e-6, 30e-6};
  s.impactor.edge_distance = 15e-6;
  s.mesh.fine_spacing = 2e-6;
  s.mesh.coarse_spacing = 2e-6;
  s.mesh.fine_radius = 0;
  s.mesh.jitter = jitter;
  s.mesh.seed = seed;
  return s;
}

}  // namespace pdsfem::bench

// The benchmarks' common scene: the 25 um sphere on the study's 150 x 150 x 60 um plate, graded
// from a fine spacing chosen (by bisection on estimate_node_count) to give about `nodes` nodes.
#pragma once

#include <cmath>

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

}  // namespace pdsfem::bench

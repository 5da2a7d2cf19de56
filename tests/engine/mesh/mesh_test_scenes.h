// Scenes shared by the mesh tests and the mesh benchmark: small enough for a unit test (tens of
// thousands of nodes), with a coarse/fine ratio of 4 so that both ends of the grading fall on
// octree levels.
#pragma once

#include "pdsfem/scene.h"

namespace pdsfem::testing {

// About 38k nodes: a 40 x 40 x 20 um plate, 0.275 um spacing within 4 um of the impact point,
// 1.1 um far from it.
inline Scene small_mesh_scene() {
  Scene s = default_scene();
  s.name = "small_mesh";
  s.plate.size = {40e-6, 40e-6, 20e-6};
  s.impactor.diameter = 5e-6;
  s.impactor.edge_distance = 5e-6;
  s.mesh.fine_spacing = 0.275e-6;
  s.mesh.coarse_spacing = 1.1e-6;
  s.mesh.fine_radius = 4e-6;
  s.mesh.grading = 0.3;
  return s;
}

// The same plate and grading with every spacing scaled by `factor` (node count ~ factor^-3).
inline Scene scaled_mesh_scene(Scene s, double factor) {
  s.mesh.fine_spacing *= factor;
  s.mesh.coarse_spacing *= factor;
  return s;
}

}  // namespace pdsfem::testing

// The isotropic mesh generator (mesh.generator "isotropic"): CGAL Mesh_3's Delaunay refinement of
// the plate's box with its twelve edges protected, sized by the scene's spacing field, then ODT
// smoothing, sliver perturbation and exudation. Its points have no lattice and so no preferred
// planes (docs/fracture.md sections 38 and 39). Internal to the mesh layer.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "pdsfem/scene.h"
#include "pdsfem/status.h"

namespace pdsfem::mesh_detail {

struct IsotropicMesh {
  std::vector<double> xyz;                        // packed x, y, z per node, m; box-face nodes exactly on it
  std::vector<std::array<std::int32_t, 4>> tets;  // positively oriented
};

// Meshes the scene's plate. Sequential, with fixed-seed random streams (the mesh seed seeds them)
// and no time limits, so the same scene gives the same mesh, bit for bit, on a given build.
Result<IsotropicMesh> isotropic_mesh(const Scene& scene);

}  // namespace pdsfem::mesh_detail

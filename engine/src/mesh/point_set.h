// The mesh's point set: a graded body-centred-cubic (BCC) lattice on a 2:1-balanced octree,
// jittered deterministically from a seed. Internal to the mesh layer.
#pragma once

#include <cstdint>
#include <vector>

#include "pdsfem/scene.h"
#include "pdsfem/status.h"

namespace pdsfem::mesh_detail {

struct PointSet {
  std::vector<double> xyz;          // packed x, y, z per point, m
  std::vector<double> lattice_xyz;  // the same points before jitter (the sliver repair's fallback)
  std::int64_t frozen = 0;          // points of transition leaves, left unjittered
  int levels = 0;                   // octree levels below the root grid
  std::int64_t leaves = 0;          // leaf cells of the octree
  std::size_t size() const { return xyz.size() / 3; }
};

// Refinement threshold: a cell splits while its longest edge exceeds kRefineSlack times the BCC edge
// that the sizing function asks for at the cell's point closest to the impact point. Cells then end
// with edges in (a/2, 1.41 a]; the slack offsets the bias of the closest-point rule and the extra
// cells of the 2:1 balance, so that the node count lands near estimate_node_count (measured).
inline constexpr double kRefineSlack = 1.7;

// Builds the points of the scene's plate. Every box corner is a point, and every point on a box face,
// edge or corner stays there, so the convex hull of the set is the box. Same scene, same bits.
Result<PointSet> generate_points(const Scene& scene);

}  // namespace pdsfem::mesh_detail

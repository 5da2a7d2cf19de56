// Delaunay tetrahedralization of a point set, the mesh layer's only door to CGAL.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "pdsfem/status.h"

namespace pdsfem::mesh_detail {

using Tet = std::array<std::int32_t, 4>;

// Sliver repair: while some tet is bad, every node of every bad tet moves to its fallback position
// (its unjittered lattice point) and the triangulation is updated locally; at most max_rounds times.
struct SliverRepair {
  const std::vector<double>* fallback_xyz = nullptr;  // packed, same size as the points
  std::function<bool(const std::vector<double>& xyz, const Tet& tet)> is_bad;
  int max_rounds = 0;
};

struct Triangulation {
  std::vector<Tet> tets;   // four indices into the input, positively oriented
  std::int64_t moved = 0;  // points moved back by the repair
  int repair_rounds = 0;   // rounds that found bad tets
};

// Delaunay triangulation of `xyz` (packed x, y, z; points the repair moves are updated in place).
// Sequential and so deterministic: the same input gives the same tets in the same order.
Result<Triangulation> delaunay_tets(std::vector<double>& xyz, const SliverRepair& repair);

}  // namespace pdsfem::mesh_detail

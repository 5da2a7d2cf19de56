// One of the two translation units that include CGAL (DESIGN.md "Dependencies stay in their rooms";
// the other is isotropic_mesh.cpp). CGAL's
// Delaunay_triangulation_3 with exact predicates and inexact constructions: the predicates decide
// the combinatorics exactly, so the triangulation is valid even where the jittered lattice is nearly
// degenerate. The range insert spatially sorts the points (with a fixed-seed shuffle) before
// inserting, which is both fast and deterministic; the input index rides along as vertex info. The
// parallel tag is not used: its result depends on thread scheduling. The sliver repair moves nodes
// of bad tets back to their lattice points with CGAL's local move, in ascending node order, so it is
// deterministic too.
#include "mesh/delaunay.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <iterator>
#include <utility>

#include "mesh/quality.h"

namespace pdsfem::mesh_detail {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<std::int32_t, Kernel>;
using DataStructure = CGAL::Triangulation_data_structure_3<VertexBase, CGAL::Delaunay_triangulation_cell_base_3<Kernel>,
                                                           CGAL::Sequential_tag>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, DataStructure>;
using Point = Kernel::Point_3;

Tet cell_tet(const Delaunay::Cell_handle& c) {
  return {c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()};
}

// Indices of the nodes of the bad cells among `cells`, ascending so that they move in a fixed order.
std::vector<std::int32_t> nodes_of_bad_cells(const std::vector<Delaunay::Cell_handle>& cells, const Delaunay& dt,
                                             const std::vector<double>& xyz, const SliverRepair& repair) {
  std::vector<std::int32_t> nodes;
  for (const auto& c : cells) {
    if (dt.is_infinite(c)) continue;
    Tet t = cell_tet(c);
    if (repair.is_bad(xyz, t)) nodes.insert(nodes.end(), t.begin(), t.end());
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

// Moves nodes back to their fallback positions; returns the ones that moved.
std::vector<std::int32_t> move_back(Delaunay& dt, std::vector<Delaunay::Vertex_handle>& handle,
                                    std::vector<double>& xyz, const std::vector<double>& fallback,
                                    const std::vector<std::int32_t>& nodes) {
  std::vector<std::int32_t> moved;
  for (std::int32_t i : nodes) {
    const double* f = &fallback[3 * i];
    if (f[0] == xyz[3 * i] && f[1] == xyz[3 * i + 1] && f[2] == xyz[3 * i + 2]) continue;
    Delaunay::Vertex_handle v = dt.move_if_no_collision(handle[i], Point(f[0], f[1], f[2]));
    if (v->info() != i) continue;  // another point sits there: keep this one
    handle[i] = v;
    std::copy(f, f + 3, &xyz[3 * i]);
    moved.push_back(i);
  }
  return moved;
}

// Nodes a move can affect: the moved nodes and their neighbours before the move (removing a vertex
// retriangulates its star, whose new cells are made of its old neighbours only).
std::vector<std::int32_t> with_neighbours(const Delaunay& dt, const std::vector<Delaunay::Vertex_handle>& handle,
                                          const std::vector<std::int32_t>& nodes) {
  std::vector<Delaunay::Vertex_handle> adjacent;
  for (std::int32_t i : nodes) dt.finite_adjacent_vertices(handle[i], std::back_inserter(adjacent));
  std::vector<std::int32_t> out(nodes);
  for (const auto& v : adjacent) out.push_back(v->info());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Cells around the given nodes, each once.
std::vector<Delaunay::Cell_handle> cells_around(const Delaunay& dt, const std::vector<Delaunay::Vertex_handle>& handle,
                                                const std::vector<std::int32_t>& nodes) {
  std::vector<Delaunay::Cell_handle> cells;
  for (std::int32_t i : nodes) dt.finite_incident_cells(handle[i], std::back_inserter(cells));
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  return cells;
}

void repair_slivers(Delaunay& dt, std::vector<double>& xyz, const SliverRepair& repair, Triangulation& out) {
  if (repair.max_rounds <= 0 || !repair.fallback_xyz) return;
  std::vector<Delaunay::Vertex_handle> handle(xyz.size() / 3);
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) handle[v->info()] = v;
  std::vector<Delaunay::Cell_handle> cells;
  cells.reserve(dt.number_of_finite_cells());
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) cells.push_back(c);
  for (int round = 0; round < repair.max_rounds; ++round) {
    std::vector<std::int32_t> bad = nodes_of_bad_cells(cells, dt, xyz, repair);
    if (bad.empty()) return;
    std::vector<std::int32_t> affected = with_neighbours(dt, handle, bad);
    std::vector<std::int32_t> moved = move_back(dt, handle, xyz, *repair.fallback_xyz, bad);
    if (moved.empty()) return;
    out.moved += static_cast<std::int64_t>(moved.size());
    out.repair_rounds = round + 1;
    cells = cells_around(dt, handle, affected);
  }
}

}  // namespace

Result<Triangulation> delaunay_tets(std::vector<double>& xyz, const SliverRepair& repair) {
  const std::size_t n = xyz.size() / 3;
  if (n < 4) return Status::internal("delaunay: fewer than 4 points");
  if (n > static_cast<std::size_t>(INT32_MAX)) return Status::invalid("/mesh", "more than 2^31 nodes");
  std::vector<std::pair<Point, std::int32_t>> input;
  input.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    input.emplace_back(Point(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]), static_cast<std::int32_t>(i));
  Delaunay dt(input.begin(), input.end());
  input = {};
  if (dt.number_of_vertices() != n) return Status::internal("delaunay: duplicate points in the point set");
  if (dt.dimension() != 3) return Status::internal("delaunay: the points are coplanar");

  Triangulation out;
  repair_slivers(dt, xyz, repair, out);
  out.tets.reserve(dt.number_of_finite_cells());
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    Tet t = cell_tet(c);
    if (signed_volume6(xyz, t) < 0) std::swap(t[2], t[3]);
    out.tets.push_back(t);
  }
  return out;
}

}  // namespace pdsfem::mesh_detail

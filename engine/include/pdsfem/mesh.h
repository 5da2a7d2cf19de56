// The tetrahedral mesh of the plate: points and tetrahedra, renumbered for locality, and its
// quality. Structs of arrays, integer indices, no pointers (DESIGN.md "Data layout").
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "pdsfem/scene.h"
#include "pdsfem/status.h"

namespace pdsfem {

struct MeshQuality {
  double min_dihedral_deg = 0;  // smallest dihedral angle over all tets
  double max_dihedral_deg = 0;
  double min_radius_ratio = 0;  // 3 r_in / r_circ, 1 for the regular tet
  double mean_radius_ratio = 0;
  double min_volume = 0;              // m^3
  std::int64_t slivers = 0;           // tets with radius ratio below kSliverRadiusRatio
  double min_edge = 0, max_edge = 0;  // m
  // Worst tet's sqrt(sum of face areas^2) / volume (a per-tet frequency estimate, omega ~ c times it)
  // over that of the regular tet with the same mean edge: how much that tet alone cuts the stable
  // time step against a well-shaped tet of its size. 1 for the regular tet.
  double max_frequency_factor = 0;
  // The mesh's largest frequency estimate over the largest a mesh of regular tets with the same mean
  // edges would have: the factor by which tet shapes cut this mesh's stable step (<= the above).
  double dt_ratio = 0;
};

// Tets whose radius ratio falls below this count as slivers in the quality report.
inline constexpr double kSliverRadiusRatio = 0.1;

// build_mesh refuses a mesh whose max_frequency_factor exceeds this: such a tet would cut the stable
// step by more than this factor. Chosen from measurements: the unjittered graded lattice gives 1.75,
// the jittered one 10-1700 before the sliver repair (which sends nodes of tets above 2.5 back to the
// lattice) and 1.8-2.5 after it (test scene, seeds 1-8, and the 100k / 1M benchmark scenes); 4
// leaves room for other scenes while still refusing any true sliver.
inline constexpr double kMaxFrequencyFactor = 4.0;

struct Mesh {
  // Node coordinates in the reference configuration, m. Node ids follow a space-filling curve.
  std::vector<double> x, y, z;
  // Four node ids per tet, positively oriented (det[x1-x0, x2-x0, x3-x0] > 0), tets sorted by
  // their lowest node id so that a sweep over tets walks the nodes in order.
  std::vector<std::array<std::int32_t, 4>> tets;
  // Reference box [0, X] x [0, Y] x [0, Z].
  std::array<double, 3> box = {0, 0, 0};

  std::int64_t node_count() const { return static_cast<std::int64_t>(x.size()); }
  std::int64_t tet_count() const { return static_cast<std::int64_t>(tets.size()); }
};

struct MeshStats {
  std::int64_t nodes = 0, tets = 0;
  MeshQuality quality;
  double seconds_points = 0, seconds_delaunay = 0, seconds_renumber = 0;
  double seconds_quality = 0;
  double estimated_nodes = 0;               // estimate_node_count of the scene, for comparison
  int octree_levels = 0;                    // refinement levels below the root grid
  std::int64_t flat_hull_tets_removed = 0;  // near-zero-volume tets with a face on the box, removed
  std::int64_t frozen_nodes = 0;            // nodes at 2:1 level transitions, kept on the lattice (no jitter)
  std::int64_t repaired_nodes = 0;          // nodes of sliver-like tets moved back to the lattice
  int repair_rounds = 0;                    // rounds of that repair that found bad tets
};

// Node spacing h(x) of the scene: fine within fine_radius of the impact point, growing by
// `grading` per metre of distance beyond it, capped at coarse_spacing.
double target_spacing(const Scene& scene, const std::array<double, 3>& point);

// Estimated node count of the scene's mesh, without building it (used to refuse absurd scenes).
double estimate_node_count(const Scene& scene);

// Builds the graded, seeded mesh of the scene's plate. Same scene, same bits.
Result<Mesh> build_mesh(const Scene& scene, MeshStats* stats = nullptr);

// Quality of an existing mesh.
MeshQuality measure_quality(const Mesh& mesh);

// Uniform mesh of a box without CGAL: a grid of cells, each split into six tets around its main
// diagonal (Kuhn/Freudenthal), conforming across cells. For tests that need a known mesh.
Mesh structured_box_mesh(std::array<double, 3> box, std::array<int, 3> cells);

}  // namespace pdsfem

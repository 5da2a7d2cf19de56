// The discrete model the solver steps: per-tet gradients (the PDS-FEM B of each particle), volumes,
// lumped masses, fixed degrees of freedom, the dual boundaries (facets) and the block schedule that
// makes the parallel force sweep deterministic.
//
// Hot data, read every force evaluation (bytes per tet = 16 ids + 80 gradient/volume = 96):
//   tets[t]   4 node ids,   grad[t] the gradients of local nodes 1..3 (node 0's is minus their sum,
//   also after breaks, since a break adds s/V to one node's gradient and subtracts it from another's)
//   and the volume.
// Cold data (fracture, output): facet area vectors per tet edge, the edge list.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "model/material.h"
#include "pdsfem/mesh.h"
#include "pdsfem/scene.h"

namespace pdsfem::model {

// Local edges of a tet, in the order used by every per-tet-edge array.
inline constexpr int kTetEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

struct TetGradient {
  double g[9];    // gradients of the shape functions of local nodes 1, 2, 3 (xyz each), 1/m
  double volume;  // m^3
};

// Per-level list of independent blocks: block b of level l covers tets [begin[b], begin[b+1]).
struct BlockSchedule {
  int block_shift = 12;  // level-0 blocks hold 2^block_shift consecutive node ids
  std::vector<std::vector<std::int64_t>> level_block_begin;
};

// A part of the schedule: the tets one rank of a decomposed run sweeps (parallel/decomposition.h).
// Per level, the schedule's blocks in order, each a list of runs of consecutive tets; a block's runs
// share nodes and go in order on one thread, and blocks of one level share none. Every node thus
// receives its tets' forces in the schedule's order, as in the whole sweep.
struct ScheduleSubset {
  std::vector<std::array<std::int64_t, 2>> runs;                 // [first tet, end tet)
  std::vector<std::vector<std::int64_t>> level_block_run_begin;  // block b's runs: [begin[b], begin[b+1])
  std::vector<std::array<std::int64_t, 2>> node_runs;            // the nodes its tets touch: [first, end)
};

struct Model {
  Material material;
  std::array<double, 3> box;
  std::int64_t nodes = 0;

  // Reference positions, packed xyz (3 * nodes).
  std::vector<double> position;
  // Lumped mass per node (kg) and inverse mass per degree of freedom, 0 where the dof is fixed.
  std::vector<double> mass;
  std::vector<double> inverse_mass_dof;

  // Tets in schedule order (not the mesh's order).
  std::vector<std::array<std::int32_t, 4>> tets;
  std::vector<TetGradient> grad;
  BlockSchedule schedule;

  // Dual facets: per tet and local edge, the area vector oriented from the edge's first to its
  // second local node, and its area. Index 6 * tet + local edge.
  std::vector<std::array<double, 3>> facet_vector;
  std::vector<double> facet_area;

  // Dual boundaries = mesh edges a < b; tets around each in CSR form (6 * tet + local edge).
  std::vector<std::array<std::int32_t, 2>> edges;
  std::vector<std::int64_t> edge_facet_begin;
  std::vector<std::int64_t> edge_facets;
  std::vector<double> edge_area;  // m^2, total boundary area
  // Per boundary, from the reference geometry alone (fixed for the run): the unit normal
  // n = S / |S| of the summed area vector S (from a to b), |S| (m^2), and the opening stiffness
  // k_n = sum_t [lambda (n.s_t)^2 + mu (|s_t|^2 + (n.s_t)^2)] / V_t (N/m), so that a normal jump
  // alpha n across the boundary stores alpha^2 k_n / 2 in its tets.
  std::vector<std::array<double, 3>> edge_normal;
  std::vector<double> edge_projected_area;
  std::vector<double> edge_normal_stiffness;
  // Q = sum_t [lambda s_t (x) s_t + mu (|s_t|^2 I + s_t (x) s_t)] / V_t (N/m; xx, yy, zz, yz, xz, xy):
  // a jump alpha m across the boundary stores alpha^2 m.Q.m / 2 in its tets (k_n = n.Q.n).
  std::vector<std::array<double, 6>> edge_opening_stiffness;
  // Edge id of each tet-local edge (6 * tet + local edge).
  std::vector<std::int32_t> tet_edge;

  double total_mass() const;
};

// Builds the model of a mesh with the scene's material and the study's boundary conditions.
Model build_model(const Scene& scene, const Mesh& mesh);

// Gradient and volume of one tet from its corner positions.
TetGradient tet_gradient(const std::array<std::array<double, 3>, 4>& corners);

}  // namespace pdsfem::model

// Per-tet shape measures and the repair of flat hull tets. Internal to the mesh layer.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "pdsfem/mesh.h"

namespace pdsfem::mesh_detail {

struct TetShape {
  double volume = 0;                                 // m^3
  double min_dihedral = 0, max_dihedral = 0;         // radians
  double radius_ratio = 0;                           // 3 r_in / r_circ
  double min_edge = 0, max_edge = 0, mean_edge = 0;  // m
  double frequency = 0;                              // sqrt(sum of face areas^2) / volume, 1/m (see quality.cpp)
  double frequency_factor = 0;                       // frequency over that of the regular tet of edge mean_edge
};

TetShape tet_shape(const std::array<std::array<double, 3>, 4>& nodes);
TetShape tet_shape(const Mesh& mesh, const std::array<std::int32_t, 4>& tet);

// Six times the signed volume of a tet of packed coordinates, in doubles: positive for the
// orientation Mesh.tets promises (the generators check it in the arithmetic later layers use).
double signed_volume6(const std::vector<double>& xyz, const std::array<std::int32_t, 4>& tet);

// Frequency factor of a tet of packed coordinates (the sliver repair's test).
double frequency_factor(const std::vector<double>& xyz, const std::array<std::int32_t, 4>& tet);

// Removes tets of near-zero volume (below kFlatVolumeFraction of the regular tet of their mean edge)
// that have a face on the box surface, which are the only ones whose removal leaves a valid mesh of
// (nearly) the same body. Returns how many it removed.
inline constexpr double kFlatVolumeFraction = 1e-3;
std::int64_t remove_flat_hull_tets(Mesh& mesh);

}  // namespace pdsfem::mesh_detail

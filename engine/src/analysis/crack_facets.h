// The geometry of the broken dual boundaries: per boundary its area, centroid and normal (for the
// morphology rules), and the triangle surface of all of them (for the crack files and pictures).
// A boundary's surface is, in every tet around its edge ab, the triangles (m_ab, g_abc, g_T) and
// (m_ab, g_abd, g_T) of the barycentric dual (model/barycentric_dual.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "io/crack_surface.h"
#include "model/model.h"
#include "pdsfem/scene.h"

namespace pdsfem::analysis {

// Where the sphere struck and the length scales the rules compare against.
struct ImpactFrame {
  std::array<double, 3> point{};  // m, (X/2, Y, Z - d)
  double edge_distance = 0;       // m, d
  double sphere_radius = 0;       // m
  double contact_radius = 0;      // m, Hertz contact radius at the peak (a length scale only)
};
ImpactFrame impact_frame(const Scene& scene);

struct CrackFacet {
  std::int32_t edge = 0;
  double area = 0;                   // m^2
  std::array<double, 3> centroid{};  // m, area-weighted over its triangles
  std::array<double, 3> normal{};    // unit, from edges[edge][0] towards edges[edge][1]
};

// One entry per broken boundary, in edge id order.
std::vector<CrackFacet> crack_facets(const model::Model& model, const std::vector<std::uint8_t>& broken);

// The triangles of every broken boundary with shared corners (edge midpoints, face centroids and
// tet centroids appear once), in edge id order; deterministic.
io::CrackSurface crack_surface(const model::Model& model, const std::vector<std::uint8_t>& broken,
                               const ImpactFrame& frame);

}  // namespace pdsfem::analysis

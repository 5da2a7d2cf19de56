// Synthetic crack sets on a Kuhn-box model (1 um cells): each breaks the boundaries whose edge
// crosses a known surface, so the morphology rules can be checked against known numbers.
#pragma once

#include <cmath>
#include <functional>
#include <numbers>

#include "analysis/crack_facets.h"
#include "engine/box_model.h"

namespace pdsfem::testing {

struct Plate {
  model::Model model;
  analysis::ImpactFrame frame;
  std::vector<std::uint8_t> broken;
};

// A 41 x 20 x 41 um plate of 1 um cells struck at (X/2, Y, Z - d) by a 25 um sphere.
inline Plate synthetic_plate(double d) {
  Plate p;
  p.model = box_model({41e-6, 20e-6, 41e-6}, {41, 20, 41});
  p.frame.point = {20.5e-6, 20e-6, 41e-6 - d};
  p.frame.edge_distance = d;
  p.frame.sphere_radius = 12.5e-6;
  p.frame.contact_radius = 3e-6;
  p.broken.assign(p.model.edges.size(), 0);
  return p;
}

// Impact-frame coordinates of a point: r (horizontal distance from the load axis), azimuth theta
// (from +x towards +z), depth below the top face, all in um.
struct Polar {
  double r, theta, depth, dx, dz;
};
inline Polar polar(const Plate& p, const double* x) {
  const double dx = (x[0] - p.frame.point[0]) * 1e6, dz = (x[2] - p.frame.point[2]) * 1e6;
  return {std::hypot(dx, dz), std::atan2(dz, dx), (p.model.box[1] - x[1]) * 1e6, dx, dz};
}

// Breaks every boundary whose edge has `level` of opposite signs at its ends and whose midpoint
// passes `where`; returns the count.
inline int break_crossing(Plate& p, const std::function<double(const Polar&)>& level,
                          const std::function<bool(const Polar&)>& where) {
  int count = 0;
  for (std::size_t e = 0; e < p.model.edges.size(); ++e) {
    const double* a = &p.model.position[3 * p.model.edges[e][0]];
    const double* b = &p.model.position[3 * p.model.edges[e][1]];
    const double mid[3] = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
    if ((level(polar(p, a)) < 0) == (level(polar(p, b)) < 0) || !where(polar(p, mid))) continue;
    if (!p.broken[e]) ++count;
    p.broken[e] = 1;
  }
  return count;
}

// A cone crack: flank r = r0 + depth / tan(angle), from the surface down to max_depth (um, deg).
inline void break_cone(Plate& p, double r0, double angle_deg, double max_depth) {
  const double cot = 1.0 / std::tan(angle_deg * std::numbers::pi / 180);
  break_crossing(
      p, [=](const Polar& q) { return q.r - (r0 + q.depth * cot); },
      [=](const Polar& q) { return q.depth <= max_depth; });
}

// A half-plane through the load axis at azimuth theta, from r_in to r_out, down to max_depth.
inline void break_radial(Plate& p, double theta_deg, double r_in, double r_out, double max_depth) {
  const double th = theta_deg * std::numbers::pi / 180, c = std::cos(th), s = std::sin(th);
  break_crossing(
      p, [=](const Polar& q) { return -q.dx * s + q.dz * c; },
      [=](const Polar& q) {
        const double along = q.dx * c + q.dz * s;
        return along >= r_in && along <= r_out && q.depth <= max_depth;
      });
}

// A detached chip: the quarter ellipsoid of semi-axes (a along x, b down y, c into z) at the corner
// of the top face and the chipping wall, centred on x = X/2; every boundary around it breaks.
inline std::vector<bool> break_chip(Plate& p, double a, double b, double c) {
  const auto& m = p.model;
  std::vector<bool> inside(static_cast<std::size_t>(m.nodes));
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    const double* x = &m.position[3 * n];
    const double u = (x[0] - m.box[0] / 2) * 1e6 / a, v = (m.box[1] - x[1]) * 1e6 / b, w = (m.box[2] - x[2]) * 1e6 / c;
    inside[n] = u * u + v * v + w * w < 1;
  }
  for (std::size_t e = 0; e < m.edges.size(); ++e)
    if (inside[m.edges[e][0]] != inside[m.edges[e][1]]) p.broken[e] = 1;
  return inside;
}

}  // namespace pdsfem::testing

// The node spacing field h(x) of a scene and the node count it implies. Spacing means
// (volume per node)^(1/3), the study's "average nodal distance".
#include <algorithm>
#include <cmath>

#include "pdsfem/mesh.h"

namespace pdsfem {

double target_spacing(const Scene& scene, const std::array<double, 3>& p) {
  const auto c = impact_geometry(scene).impact_point;
  double r = std::sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) + (p[2] - c[2]) * (p[2] - c[2]));
  double h = scene.mesh.fine_spacing + scene.mesh.grading * std::max(0.0, r - scene.mesh.fine_radius);
  return std::min(h, scene.mesh.coarse_spacing);
}

namespace {

double spacing_at_distance(const Scene& scene, double r) {
  double h = scene.mesh.fine_spacing + scene.mesh.grading * std::max(0.0, r - scene.mesh.fine_radius);
  return std::min(h, scene.mesh.coarse_spacing);
}

// Integral of h(x)^-3 over a box, refined only where h varies across the box by more than 10%
// (h depends on the distance to the impact point, whose range over a box is cheap to bound).
double count_in_box(const Scene& scene, std::array<double, 3> lo, std::array<double, 3> hi, int depth) {
  const auto c = impact_geometry(scene).impact_point;
  double near2 = 0, far2 = 0;
  std::array<double, 3> mid;
  for (int d = 0; d < 3; ++d) {
    mid[d] = 0.5 * (lo[d] + hi[d]);
    double gap = std::max({lo[d] - c[d], 0.0, c[d] - hi[d]});
    double reach = std::max(std::abs(c[d] - lo[d]), std::abs(hi[d] - c[d]));
    near2 += gap * gap, far2 += reach * reach;
  }
  const double h_near = spacing_at_distance(scene, std::sqrt(near2));
  const double h_far = spacing_at_distance(scene, std::sqrt(far2));
  if (depth >= 14 || h_far - h_near <= 0.1 * h_near) {
    double h = target_spacing(scene, mid);
    return (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]) / (h * h * h);
  }
  double sum = 0;
  for (int octant = 0; octant < 8; ++octant) {
    std::array<double, 3> a, b;
    for (int d = 0; d < 3; ++d) {
      bool upper = (octant >> d) & 1;
      a[d] = upper ? mid[d] : lo[d];
      b[d] = upper ? hi[d] : mid[d];
    }
    sum += count_in_box(scene, a, b, depth + 1);
  }
  return sum;
}

}  // namespace

double estimate_node_count(const Scene& scene) { return count_in_box(scene, {0, 0, 0}, scene.plate.size, 0); }

}  // namespace pdsfem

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

// Integral of h(x)^-3 over a box, refined where h varies across the box.
double count_in_box(const Scene& scene, std::array<double, 3> lo, std::array<double, 3> hi, int depth) {
  std::array<double, 3> mid = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  double h = target_spacing(scene, mid);
  double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                          (hi[2] - lo[2]) * (hi[2] - lo[2]));
  // h is Lipschitz with constant `grading`, so its variation over the box is at most grading * diag.
  if (depth >= 12 || scene.mesh.grading * diag < 0.1 * h) {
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

double estimate_node_count(const Scene& scene) {
  return count_in_box(scene, {0, 0, 0}, scene.plate.size, 0);
}

}  // namespace pdsfem

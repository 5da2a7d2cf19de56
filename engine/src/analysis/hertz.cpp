#include "analysis/hertz.h"

#include <algorithm>
#include <cmath>

namespace pdsfem::analysis {

HertzImpact hertz_impact(const Scene& scene) {
  const ImpactGeometry g = impact_geometry(scene);
  const double e_star = scene.glass.young_modulus / (1 - scene.glass.poisson_ratio * scene.glass.poisson_ratio);
  const double k = 4.0 / 3.0 * e_star * std::sqrt(g.radius);
  const double v0 = scene.impactor.velocity;
  HertzImpact h;
  h.max_approach = std::pow(5.0 * g.mass * v0 * v0 / (4.0 * k), 0.4);
  h.peak_force = k * std::pow(h.max_approach, 1.5);
  h.contact_time = 2.9433 * h.max_approach / v0;
  h.contact_radius = std::sqrt(g.radius * h.max_approach);
  return h;
}

}  // namespace pdsfem::analysis

namespace pdsfem {

// Here rather than in io/: the rule is Hertz's, and the parser only calls it.
double auto_fine_radius(const Scene& scene) {
  return std::max(5 * analysis::hertz_impact(scene).contact_radius, 4 * scene.mesh.fine_spacing);
}

void resolve_auto_fields(Scene& scene) {
  if (scene.mesh.fine_radius_auto) scene.mesh.fine_radius = auto_fine_radius(scene);
}

}  // namespace pdsfem

namespace pdsfem::analysis {

double hertz_force(const HertzImpact& h, double t) {
  if (t < 0 || t > h.contact_time) return 0;
  return h.peak_force * std::pow(std::sin(M_PI * t / h.contact_time), 1.5);
}

}  // namespace pdsfem::analysis

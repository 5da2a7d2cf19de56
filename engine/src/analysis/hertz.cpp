#include "analysis/hertz.h"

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

double hertz_force(const HertzImpact& h, double t) {
  if (t < 0 || t > h.contact_time) return 0;
  return h.peak_force * std::pow(std::sin(M_PI * t / h.contact_time), 1.5);
}

}  // namespace pdsfem::analysis

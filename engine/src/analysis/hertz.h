// Hertz theory of a rigid sphere striking an elastic half-space (the study's Eq. 16; Johnson,
// Contact Mechanics, section 11.4): the reference for the contact force and contact time.
#pragma once

#include "pdsfem/scene.h"

namespace pdsfem::analysis {

struct HertzImpact {
  double peak_force;      // N
  double max_approach;    // m, delta_max
  double contact_time;    // s, 2.9433 delta_max / V0
  double contact_radius;  // m, at delta_max
};

HertzImpact hertz_impact(const Scene& scene);

// The Hertz force history F(t) = F_max sin^(3/2)(pi t / t_c) for 0 <= t <= t_c, else 0.
double hertz_force(const HertzImpact& h, double t);

}  // namespace pdsfem::analysis

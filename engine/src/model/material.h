// Isotropic linear elasticity of the glass: Lame constants and wave speeds from E, nu, rho.
#pragma once

#include <cmath>

#include "pdsfem/scene.h"

namespace pdsfem::model {

struct Material {
  double lambda;   // Pa
  double mu;       // Pa
  double density;  // kg/m^3

  double p_wave_speed() const { return std::sqrt((lambda + 2 * mu) / density); }
  double s_wave_speed() const { return std::sqrt(mu / density); }
};

inline Material material_of(const GlassParams& g) {
  double e = g.young_modulus, nu = g.poisson_ratio;
  return {e * nu / ((1 + nu) * (1 - 2 * nu)), e / (2 * (1 + nu)), g.density};
}

}  // namespace pdsfem::model

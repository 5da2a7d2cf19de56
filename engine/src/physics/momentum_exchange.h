// The impulse of one contact between two bodies a and b (the sphere and a particle, or the two
// particles of a broken boundary), shared by the sphere contact and the crack-face collisions so
// that both offer the same models (pdsfem-notes.md section 3).
//
// Inputs: the relative velocity rel = v_b - v_a, the unit normal n from a to b (the bodies approach
// when rel.n < 0), and per component the summed inverse mass w_i = 1/m_a,i + 1/m_b,i (0 where that
// component takes no part, a fixed dof against the sphere). Output: the impulse J, applied as
// v_b += J_i / m_b,i and v_a -= J_i / m_a,i, so rel changes by w_i J_i.
//   kPaper:        J_i = -(1 + e) rel_i / w_i, the study's exchange on the whole relative velocity:
//                  the tangential part is reversed (a tangential restitution of +1).
//   kFrictionless: the same on the normal part rel.n n only (Hertz's assumption).
//   kCoulomb:      the frictionless impulse J_n plus a tangential impulse that would stop the
//                  sliding, J_t,i = -rel_t,i / w_i, scaled down to |J_t| <= mu |J_n|: the sliding
//                  slows or stops and never reverses.
#pragma once

#include <cmath>

#include "pdsfem/scene.h"

namespace pdsfem::physics {

inline void contact_impulse(ContactModel kind, double e, double mu, const double rel[3], const double n[3],
                            const double w[3], double J[3]) {
  const double rn = rel[0] * n[0] + rel[1] * n[1] + rel[2] * n[2];
  for (int i = 0; i < 3; ++i) {
    const double part = kind == ContactModel::kPaper ? rel[i] : rn * n[i];
    J[i] = w[i] == 0 ? 0.0 : -(1 + e) * part / w[i];
  }
  if (kind != ContactModel::kCoulomb) return;
  double stick[3], stick2 = 0, normal2 = J[0] * J[0] + J[1] * J[1] + J[2] * J[2];
  for (int i = 0; i < 3; ++i) {
    stick[i] = w[i] == 0 ? 0.0 : -(rel[i] - rn * n[i]) / w[i];
    stick2 += stick[i] * stick[i];
  }
  if (stick2 == 0) return;
  const double limit = mu * std::sqrt(normal2), size = std::sqrt(stick2);
  const double scale = size <= limit ? 1.0 : limit / size;
  for (int i = 0; i < 3; ++i) J[i] += scale * stick[i];
}

}  // namespace pdsfem::physics

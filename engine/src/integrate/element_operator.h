// The element operator of one tet in Voigt form, shared by the element bounds of omega_max
// (stable_dt.cpp, mass_split_bound.cpp): strain = B u (B 6 x 12 from the four nodes' gradients,
// engineering shear strains), stress = D strain.
#pragma once

#include <Eigen/Dense>

#include "model/material.h"
#include "model/model.h"

namespace pdsfem::integrate {

using Voigt6 = Eigen::Matrix<double, 6, 6>;
using VoigtB = Eigen::Matrix<double, 6, 12>;

inline Voigt6 voigt_stiffness(const model::Material& mat) {
  Voigt6 d = Voigt6::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) d(i, j) = mat.lambda + (i == j ? 2 * mat.mu : 0);
  for (int i = 3; i < 6; ++i) d(i, i) = mat.mu;
  return d;
}

// B of a tet from the gradients of its local nodes 1..3 (node 0's is minus their sum).
inline VoigtB voigt_b(const model::TetGradient& tg) {
  double g[4][3];
  for (int a = 1; a < 4; ++a)
    for (int i = 0; i < 3; ++i) g[a][i] = tg.g[3 * (a - 1) + i];
  for (int i = 0; i < 3; ++i) g[0][i] = -(g[1][i] + g[2][i] + g[3][i]);
  VoigtB b = VoigtB::Zero();
  for (int a = 0; a < 4; ++a) {
    b(0, 3 * a) = g[a][0];
    b(1, 3 * a + 1) = g[a][1];
    b(2, 3 * a + 2) = g[a][2];
    b(3, 3 * a + 1) = g[a][2], b(3, 3 * a + 2) = g[a][1];
    b(4, 3 * a) = g[a][2], b(4, 3 * a + 2) = g[a][0];
    b(5, 3 * a) = g[a][1], b(5, 3 * a + 1) = g[a][0];
  }
  return b;
}

}  // namespace pdsfem::integrate

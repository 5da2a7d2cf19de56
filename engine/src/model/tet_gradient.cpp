// Linear-tet shape-function gradients. With the barycentric dual these are exactly the PDS-FEM
// B of each particle (pdsfem-notes.md section 1), so the intact model equals linear FEM.
#include <cmath>

#include "model/model.h"

namespace pdsfem::model {

TetGradient tet_gradient(const std::array<std::array<double, 3>, 4>& p) {
  // Columns e_a = p_a - p_0; gradients of N_1..N_3 are the rows of the inverse of [e1 e2 e3].
  double e[3][3];
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < 3; ++i) e[a][i] = p[a + 1][i] - p[0][i];
  // Cofactors: c_a = e_b x e_c for cyclic (a, b, c); det = e1 . (e2 x e3).
  double c[3][3];
  for (int a = 0; a < 3; ++a) {
    const double* u = e[(a + 1) % 3];
    const double* w = e[(a + 2) % 3];
    c[a][0] = u[1] * w[2] - u[2] * w[1];
    c[a][1] = u[2] * w[0] - u[0] * w[2];
    c[a][2] = u[0] * w[1] - u[1] * w[0];
  }
  double det = e[0][0] * c[0][0] + e[0][1] * c[0][1] + e[0][2] * c[0][2];
  TetGradient out;
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < 3; ++i) out.g[3 * a + i] = c[a][i] / det;
  out.volume = det / 6.0;
  return out;
}

}  // namespace pdsfem::model

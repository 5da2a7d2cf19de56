// The elastic force sweep: per tet, the displacement gradient H = sum_a u_a (x) g_a, the stress
// sigma = lambda tr(H) I + mu (H + H^T), and the nodal forces f_a = -V sigma g_a, scattered in the
// block schedule's order. This is the hot loop of the solver; it reads 96 bytes of tet data and
// gathers four nodes' displacements per tet.
#include <cstring>

#include <omp.h>

#include "physics/elastic_force.h"
#include "physics/ordered_sum.h"

namespace pdsfem::physics {
namespace {

struct TetKinematics {
  double h[9];  // displacement gradient, row-major: h[3 i + j] = d u_i / d x_j
};

inline void displacement_gradient(const model::TetGradient& g, const std::array<std::int32_t, 4>& t,
                                  const double* u, double h[9]) {
  const double* u0 = u + 3 * t[0];
  for (int i = 0; i < 9; ++i) h[i] = 0;
  for (int a = 0; a < 3; ++a) {
    const double* ua = u + 3 * t[a + 1];
    const double du[3] = {ua[0] - u0[0], ua[1] - u0[1], ua[2] - u0[2]};
    const double* ga = g.g + 3 * a;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) h[3 * i + j] += du[i] * ga[j];
  }
}

inline void stress_of(const model::Material& mat, const double h[9], double s[9]) {
  const double tr = h[0] + h[4] + h[8];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s[3 * i + j] = mat.mu * (h[3 * i + j] + h[3 * j + i]);
  s[0] += mat.lambda * tr;
  s[4] += mat.lambda * tr;
  s[8] += mat.lambda * tr;
}

inline void tet_forces(const model::Model& m, std::int64_t t, const double* u, double* f) {
  const auto& tet = m.tets[t];
  const auto& g = m.grad[t];
  double h[9], s[9];
  displacement_gradient(g, tet, u, h);
  stress_of(m.material, h, s);
  double f0[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    const double* ga = g.g + 3 * a;
    double* fa = f + 3 * tet[a + 1];
    for (int i = 0; i < 3; ++i) {
      double fi = -g.volume * (s[3 * i] * ga[0] + s[3 * i + 1] * ga[1] + s[3 * i + 2] * ga[2]);
      fa[i] += fi;
      f0[i] -= fi;
    }
  }
  double* fn0 = f + 3 * tet[0];
  for (int i = 0; i < 3; ++i) fn0[i] += f0[i];
}

void sweep(const model::Model& m, const double* u, double* f) {
  const std::int64_t n3 = 3 * m.nodes;
#pragma omp for schedule(static)
  for (std::int64_t i = 0; i < n3; ++i) f[i] = 0;
  for (const auto& begins : m.schedule.level_block_begin) {
    const std::int64_t blocks = static_cast<std::int64_t>(begins.size()) - 1;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t b = 0; b < blocks; ++b)
      for (std::int64_t t = begins[b]; t < begins[b + 1]; ++t) tet_forces(m, t, u, f);
  }
}

}  // namespace

void elastic_forces(const model::Model& m, const double* u, double* f) {
  // Small models run on one thread: a parallel region costs more than their sweep.
  if (omp_in_parallel() || m.nodes < 10000) {
    sweep(m, u, f);
  } else {
#pragma omp parallel
    sweep(m, u, f);
  }
}

void tet_strain(const model::Model& m, std::int64_t t, const double* u, double eps[6]) {
  double h[9];
  displacement_gradient(m.grad[t], m.tets[t], u, h);
  eps[0] = h[0];
  eps[1] = h[4];
  eps[2] = h[8];
  eps[3] = h[5] + h[7];
  eps[4] = h[2] + h[6];
  eps[5] = h[1] + h[3];
}

double tet_strain_energy(const model::Model& m, std::int64_t t, const double* u) {
  double h[9], s[9];
  displacement_gradient(m.grad[t], m.tets[t], u, h);
  stress_of(m.material, h, s);
  double w = 0;
  for (int i = 0; i < 9; ++i) w += s[i] * h[i];
  return 0.5 * m.grad[t].volume * w;
}

double strain_energy(const model::Model& m, const double* u) {
  return ordered_sum(static_cast<std::int64_t>(m.tets.size()),
                     [&](std::int64_t t) { return tet_strain_energy(m, t, u); });
}

}  // namespace pdsfem::physics

// Element frequencies. For a tet with lumped mass rho V / 4 per node, the nonzero eigenvalues of
// M^-1 K_e are (4 / rho) times those of the 6x6 matrix D^1/2 (B B^T) D^1/2 (Voigt B, 6x12). The
// trace bounds the largest from above, so exact eigenvalues are needed only for the few tets whose
// bound can beat the best exact value found so far.
#include "integrate/stable_dt.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "integrate/element_operator.h"
#include "physics/elastic_force.h"

namespace pdsfem::integrate {
namespace {

using Mat6 = Voigt6;

// B B^T (6x6) of one tet.
Mat6 bbt(const model::TetGradient& tg) {
  const VoigtB b = voigt_b(tg);
  return b * b.transpose();
}

}  // namespace

ElementFrequency element_frequency(const model::Model& m) {
  const Mat6 d = voigt_stiffness(m.material);
  Eigen::SelfAdjointEigenSolver<Mat6> ed(d);
  const Mat6 d_half = ed.operatorSqrt();
  const std::int64_t n = static_cast<std::int64_t>(m.tets.size());
  std::vector<double> bound(n);
#pragma omp parallel for schedule(static)
  for (std::int64_t t = 0; t < n; ++t) bound[t] = (d * bbt(m.grad[t])).trace();
  std::vector<std::int64_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](auto a, auto b) { return bound[a] != bound[b] ? bound[a] > bound[b] : a < b; });
  ElementFrequency out;
  double best = 0;
  for (std::int64_t t : order) {
    if (bound[t] <= best) break;
    Mat6 s = d_half * bbt(m.grad[t]) * d_half;
    double lambda_max = Eigen::SelfAdjointEigenSolver<Mat6>(s, Eigen::EigenvaluesOnly).eigenvalues()(5);
    if (lambda_max > best) best = lambda_max, out.tet = t;
  }
  out.omega_max = std::sqrt(4.0 * best / m.material.density);
  // A regular tet of edge L: its largest element frequency scales as c_L / L with this factor.
  std::vector<double> edges;
  edges.reserve(m.edges.size());
  for (const auto& e : m.edges) {
    double l2 = 0;
    for (int i = 0; i < 3; ++i) l2 += std::pow(m.position[3 * e[1] + i] - m.position[3 * e[0] + i], 2);
    edges.push_back(std::sqrt(l2));
  }
  std::nth_element(edges.begin(), edges.begin() + edges.size() / 2, edges.end());
  const double median_edge = edges[edges.size() / 2];
  const double s3 = std::sqrt(3.0);
  std::array<std::array<double, 3>, 4> reg = {
      {{0, 0, 0},
       {median_edge, 0, 0},
       {median_edge / 2, median_edge * s3 / 2, 0},
       {median_edge / 2, median_edge * s3 / 6, median_edge * std::sqrt(2.0 / 3.0)}}};
  Mat6 s = d_half * bbt(model::tet_gradient(reg)) * d_half;
  out.omega_regular = std::sqrt(4.0 * Eigen::SelfAdjointEigenSolver<Mat6>(s, Eigen::EigenvaluesOnly).eigenvalues()(5) /
                                m.material.density);
  return out;
}

double assembled_frequency(const model::Model& m, int iterations) {
  const std::int64_t n3 = 3 * m.nodes;
  std::vector<double> x(n3), f(n3);
  // A deterministic start with components along every mode.
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  for (std::int64_t i = 0; i < n3; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    x[i] = (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * (m.inverse_mass_dof[i] > 0);
  }
  double lambda = 0;
  for (int it = 0; it < iterations; ++it) {
    physics::elastic_forces(m, x.data(), f.data());
    double num = 0, den = 0;
    for (std::int64_t i = 0; i < n3; ++i) {
      double mass = m.inverse_mass_dof[i] > 0 ? 1.0 / m.inverse_mass_dof[i] : 0;
      f[i] = -f[i] * m.inverse_mass_dof[i];  // M^-1 K x
      num += mass * x[i] * f[i];
      den += mass * x[i] * x[i];
    }
    lambda = num / den;  // Rayleigh quotient in the M inner product
    double norm = 0;
    for (std::int64_t i = 0; i < n3; ++i) norm = std::max(norm, std::abs(f[i]));
    for (std::int64_t i = 0; i < n3; ++i) x[i] = f[i] / norm;
  }
  return std::sqrt(lambda);
}

}  // namespace pdsfem::integrate

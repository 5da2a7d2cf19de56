// Griffith: a plane-strain plate with a central through crack under remote tension. The static
// solution is linear in the load, and the frozen-displacement release dW of every boundary is
// quadratic in it, so slowly increasing the tension from zero first breaks a boundary at
//   sigma_c = sigma_1 / sqrt(max over open intact boundaries of dW(sigma_1) / (G_c A)),
// which the test computes from one static solve (sparse Cholesky) per crack length.
// Theory: sigma_c = sqrt(E' G_c / (pi a)), E' = E / (1 - nu^2); the finite width W adds the factor
// 1 / sqrt(sec(pi a / W)) (Feddersen), printed beside the raw ratio.
#include <gtest/gtest.h>

#include <Eigen/Sparse>
#include <cmath>
#include <limits>

#include "engine/box_model.h"
#include "physics/elastic_force.h"
#include "physics/fracture.h"
#include "physics/griffith.h"

namespace pdsfem {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct PlateResult {
  double sigma_c;     // Pa, first break under increasing tension
  double x, y;        // m, midpoint of the first boundary to break
  double residual;    // of the static solve, relative to the largest load
  std::int32_t edge;  // the first boundary to break
};

// Bisects the load factor s (displacement s u_1) for the smallest at which the engine's fracture
// stage (every boundary a candidate, Table 1 G_c, the default release and compression test, no
// tensile strength: the energy condition alone) breaks a boundary, to 1e-4,
// starting from [lo, 2 lo] (0 or infinity when none within a factor 1024 of lo breaks first). A break changes the
// model's gradients, so each trial runs on a fresh copy of the cracked plate. `edge` gets the first boundary broken at
// the upper end.
double first_break_load(const model::Model& m, const std::vector<std::uint8_t>& broken, const std::vector<double>& u1,
                        double lo, std::int32_t* edge) {
  auto breaks = [&](double s, std::int32_t* first) {
    model::Model copy = m;
    physics::FractureSettings settings;
    settings.fracture_energy = Scene{}.glass.fracture_energy;
    physics::Fracture fracture(copy, settings);
    fracture.restore(broken);
    std::vector<double> u(u1.size());
    for (std::size_t i = 0; i < u.size(); ++i) u[i] = s * u1[i];
    std::vector<std::uint8_t> flags = broken;
    std::vector<std::int32_t> order;
    fracture.break_boundaries(u.data(), flags, 1, order);
    if (!order.empty() && first) *first = order.front();
    return !order.empty();
  };
  // Within 2^10 of the start either way, or the release formula is far off: report infinity.
  const double start = lo;
  while (breaks(lo, nullptr))
    if ((lo *= 0.5) < start / 1024) return 0;
  double hi = 2 * lo;
  while (!breaks(hi, nullptr))
    if ((lo = hi, hi *= 2) > 1024 * start) return std::numeric_limits<double>::infinity();
  while (hi - lo > 1e-4 * hi) {
    const double mid = 0.5 * (lo + hi);
    (breaks(mid, nullptr) ? hi : lo) = mid;
  }
  breaks(hi, edge);
  return hi;
}

// Solves K u = f on the free dofs with a sparse Cholesky factorisation. K is assembled per edge
// (node pairs) and per node from the model's (broken) gradients:
//   K_ab,ij = sum_t V_t [lambda g_a,i g_b,j + mu g_a,j g_b,i + mu (g_a . g_b) delta_ij].
void solve_static(const model::Model& m, const std::vector<double>& f, std::vector<double>& u) {
  std::vector<std::int64_t> index(3 * m.nodes, -1);
  std::int64_t free_dofs = 0;
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i)
    if (m.inverse_mass_dof[i] != 0) index[i] = free_dofs++;
  const double lambda = m.material.lambda, mu = m.material.mu;
  std::vector<Eigen::Triplet<double>> triplets;
  auto add_block = [&](std::int64_t a, std::int64_t b, const double* ga, const double* gb, double v) {
    const double dot = ga[0] * gb[0] + ga[1] * gb[1] + ga[2] * gb[2];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const std::int64_t r = index[3 * a + i], c = index[3 * b + j];
        if (r < 0 || c < 0) continue;
        triplets.emplace_back(r, c, v * (lambda * ga[i] * gb[j] + mu * ga[j] * gb[i] + (i == j ? mu * dot : 0)));
      }
  };
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    const auto& g = m.grad[t];
    double gr[4][3];
    for (int a = 1; a < 4; ++a)
      for (int i = 0; i < 3; ++i) gr[a][i] = g.g[3 * (a - 1) + i];
    for (int i = 0; i < 3; ++i) gr[0][i] = -(gr[1][i] + gr[2][i] + gr[3][i]);
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) add_block(m.tets[t][a], m.tets[t][b], gr[a], gr[b], g.volume);
  }
  Eigen::SparseMatrix<double> k(free_dofs, free_dofs);
  k.setFromTriplets(triplets.begin(), triplets.end());
  triplets = {};
  Eigen::VectorXd rhs(free_dofs);
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i)
    if (index[i] >= 0) rhs[index[i]] = f[i];
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(k);
  ASSERT_EQ(solver.info(), Eigen::Success);
  Eigen::VectorXd x = solver.solve(rhs);
  u.assign(3 * m.nodes, 0.0);
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i)
    if (index[i] >= 0) u[i] = x[index[i]];
}

// Plate of nz x ny cells of size h in the y-z plane, one cell thick in x with rollers on both x
// faces (plane strain; x is the fastest node index of the box mesh, which keeps the force sweep
// local), crack of half-length a along z on the mid-cell plane y_c, remote tension sigma_1 in y.
PlateResult plate_first_break(int nz, int ny, double h, double a, double griffith_stress) {
  const std::array<double, 3> box = {h, ny * h, nz * h};
  model::Model m = testing::box_model(box, {1, ny, nz});
  testing::set_rollers(m, {0});
  // Rigid modes: edge (y, z) = (0, 0) fixed in y and z, edge (0, L) in y (both x layers).
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    const double y = m.position[3 * n + 1], z = m.position[3 * n + 2];
    if (y == 0 && z == 0) m.inverse_mass_dof[3 * n + 1] = m.inverse_mass_dof[3 * n + 2] = 0;
    if (y == 0 && std::abs(z - box[2]) < 1e-3 * h) m.inverse_mass_dof[3 * n + 1] = 0;
  }
  const double y_c = (ny / 2 + 0.5) * h, z_c = 0.5 * box[2];
  std::vector<std::uint8_t> broken(m.edges.size(), 0);
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e) {
    const double ya = m.position[3 * m.edges[e][0] + 1], yb = m.position[3 * m.edges[e][1] + 1];
    const double zm = 0.5 * (m.position[3 * m.edges[e][0] + 2] + m.position[3 * m.edges[e][1] + 2]);
    if ((ya - y_c) * (yb - y_c) < 0 && std::abs(zm - z_c) < a) broken[e] = 1;
  }
  physics::apply_broken_set(m, broken);
  // Unit remote tension: nodal forces of the traction on the top and bottom faces.
  const double sigma_1 = 1e6;
  std::vector<double> f(3 * m.nodes, 0.0);
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    const double y = m.position[3 * n + 1], z = m.position[3 * n + 2];
    const bool end = z < 1e-3 * h || z > box[2] - 1e-3 * h;
    const double area = (end ? 0.5 : 1.0) * h * 0.5 * h;
    if (y > box[1] - 1e-3 * h) f[3 * n + 1] = sigma_1 * area;
    if (y < 1e-3 * h) f[3 * n + 1] = -sigma_1 * area;
  }
  std::vector<double> u;
  PlateResult out{};
  solve_static(m, f, u);
  std::vector<double> check(3 * m.nodes);
  physics::elastic_forces(m, u.data(), check.data());
  double residual = 0, scale = 0;
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i)
    if (m.inverse_mass_dof[i] != 0)
      residual = std::max(residual, std::abs(check[i] + f[i])), scale = std::max(scale, std::abs(f[i]));
  out.residual = residual / scale;
  out.sigma_c = sigma_1 * first_break_load(m, broken, u, griffith_stress / sigma_1, &out.edge);
  out.x = 0.5 * (m.position[3 * m.edges[out.edge][0] + 2] + m.position[3 * m.edges[out.edge][1] + 2]);
  out.y = 0.5 * (m.position[3 * m.edges[out.edge][0] + 1] + m.position[3 * m.edges[out.edge][1] + 1]);
  return out;
}

// Dual-boundary area per unit projected area of a planar cut between two node layers of the Kuhn
// lattice: a constant of the lattice, measured on its own 1 x 4 x 16-cell box over the middle 8
// cells (away from the ends), not on the plate under test.
double kuhn_cut_roughness() {
  const double h = 1e-6;
  model::Model m = testing::box_model({h, 4 * h, 16 * h}, {1, 4, 16});
  double area = 0;
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e) {
    const double ya = m.position[3 * m.edges[e][0] + 1], yb = m.position[3 * m.edges[e][1] + 1];
    const double zm = 0.5 * (m.position[3 * m.edges[e][0] + 2] + m.position[3 * m.edges[e][1] + 2]);
    // Half-open in z: exactly 8 periods of the lattice.
    if ((ya - 2.5 * h) * (yb - 2.5 * h) < 0 && zm > 3.99 * h && zm < 11.99 * h) area += m.edge_area[e];
  }
  return area / (h * 8 * h);
}

// The boundaries that a planar cut breaks have more area than the plane (kuhn_cut_roughness), and
// G_c is charged per boundary area (pdsfem-notes.md section 2), so the model's toughness per unit
// of projected crack area is roughness * G_c and its Griffith stress sqrt(roughness) times the
// continuum's.
//
// The discrete tip matters. On the Kuhn mesh the boundaries crossing the crack plane alternate
// between "vertical" edges (midpoints at whole cells) and diagonal ones (half cells). A crack
// whose last broken boundary is vertical (a = n + 0.1 cells) starts to grow, at its next diagonal,
// near Griffith with the effective toughness; one whose last is a diagonal (a = n - 0.1) needs
// about 20-30% more. Under increasing load the first kind breaks one boundary and becomes the
// second, so sustained growth needs the higher stress. The test asserts the first break of the
// first kind between the lattice's Griffith stress and 15% above it, the second kind within 35%,
// and the sqrt(a) scaling with the finite-width factor taken out.
TEST(GriffithPlate, CrackStartsToGrowAtTheGriffithStressAndTwiceTheCrackAtOneOverRootTwo) {
  const int nz = 128, ny = 129;
  const double h = 1e-6;
  const Scene scene;
  const double e_plane = scene.glass.young_modulus / (1 - scene.glass.poisson_ratio * scene.glass.poisson_ratio);
  std::printf("Kuhn mesh 1 x %d x %d cells of %.1f um, plane strain, W = %.0f um\n", ny, nz, h * 1e6, nz * h * 1e6);
  std::printf(
      "a_um sigma_c_MPa griffith_MPa ratio ratio_width_corr ratio_eff_G tip_z_um tip_y_um residual roughness\n");
  const double roughness = kuhn_cut_roughness();
  std::printf("Kuhn lattice: boundary area of a planar cut %.4f times the plane's\n", roughness);
  std::vector<double> corrected, raw, lower;
  for (double a_cells : {8.1, 16.2, 15.9}) {
    const double a = a_cells * h;
    const double theory = std::sqrt(e_plane * scene.glass.fracture_energy / (kPi * a));
    PlateResult r = plate_first_break(nz, ny, h, a, theory);
    const double width = 1 / std::sqrt(1 / std::cos(kPi * a / (nz * h)));
    const double effective = theory * std::sqrt(roughness) * width;
    std::printf("%.1f %.2f %.2f %.4f %.4f %.4f %.2f %.2f %.1e %.4f\n", a * 1e6, r.sigma_c * 1e-6, theory * 1e-6,
                r.sigma_c / theory, r.sigma_c / (theory * width), r.sigma_c / effective, r.x * 1e6, r.y * 1e6,
                r.residual, roughness);
    EXPECT_LT(r.residual, 1e-8);
    // The first boundary to break is at a crack tip.
    EXPECT_NEAR(std::abs(r.x - 0.5 * nz * h), a, 1.0 * h);
    EXPECT_NEAR(r.y, (ny / 2 + 0.5) * h, 1.0 * h);
    corrected.push_back(r.sigma_c / width);
    raw.push_back(r.sigma_c / theory);
    lower.push_back(std::sqrt(roughness) * width);
  }
  // The uncorrected ratio sigma_c / sqrt(E' G_c / (pi a)) on this 1 x 129 x 128-cell plate, against
  // bounds from the lattice and the plate's width alone. Below: the frozen-displacement release is
  // at most the release with the displacements relaxed (minimum potential energy), and the
  // discrete field is stiffer than the continuum's, so no boundary breaks below the Griffith stress
  // of the lattice's toughness, sqrt(roughness) times the bare one, times the width factor. Above:
  // 15% for a tip of the first kind, 35% for the second. A release formula that overstates dW (a
  // dropped e:C:e / 2V term gives 0.90 of the lower bound) fails the first.
  const double limits[3] = {1.15, 1.15, 1.35};
  for (int k = 0; k < 3; ++k) {
    EXPECT_GE(raw[k], lower[k]) << "crack " << k;
    EXPECT_LE(raw[k], limits[k] * lower[k]) << "crack " << k;
  }
  std::printf("sigma_c(2a) / sigma_c(a), finite width taken out = %.4f (1/sqrt(2) = 0.7071)\n",
              corrected[1] / corrected[0]);
  EXPECT_NEAR(corrected[1] / corrected[0], 1 / std::sqrt(2.0), 0.05 / std::sqrt(2.0));
}

}  // namespace
}  // namespace pdsfem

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

#include "engine/box_model.h"
#include "physics/elastic_force.h"
#include "physics/griffith.h"

namespace pdsfem {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct PlateResult {
  double sigma_c;   // Pa, first break under increasing tension
  double x, y;      // m, midpoint of the first boundary to break
  double residual;  // of the static solve, relative to the largest load
};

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
PlateResult plate_first_break(int nz, int ny, double h, double a, double* roughness) {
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
  double crossing_area = 0;
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e) {
    const double ya = m.position[3 * m.edges[e][0] + 1], yb = m.position[3 * m.edges[e][1] + 1];
    const double zm = 0.5 * (m.position[3 * m.edges[e][0] + 2] + m.position[3 * m.edges[e][1] + 2]);
    if ((ya - y_c) * (yb - y_c) >= 0) continue;
    crossing_area += m.edge_area[e];
    if (std::abs(zm - z_c) < a) broken[e] = 1;
  }
  // Boundary area of a cut across the whole plate per unit projected area.
  *roughness = crossing_area / (box[0] * box[2]);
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
  std::vector<physics::BoundaryRelease> swept;
  physics::all_boundary_releases(m, u.data(), swept);
  double best = 0;
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e) {
    if (broken[e] || swept[e].opening <= 0 || swept[e].tension <= 0) continue;  // the default test
    const double r = swept[e].released / (7.8125 * m.edge_area[e]);
    if (r > best) {
      best = r;
      out.x = 0.5 * (m.position[3 * m.edges[e][0] + 2] + m.position[3 * m.edges[e][1] + 2]);
      out.y = 0.5 * (m.position[3 * m.edges[e][0] + 1] + m.position[3 * m.edges[e][1] + 1]);
    }
  }
  out.sigma_c = sigma_1 / std::sqrt(best);
  return out;
}

// The boundaries that a planar cut breaks have more area than the plane: on this mesh 1.51 times
// (printed as roughness), and G_c is charged per boundary area (pdsfem-notes.md section 2), so the
// model's toughness per unit of projected crack area is roughness * G_c.
//
// The discrete tip matters. On the Kuhn mesh the boundaries crossing the crack plane alternate
// between "vertical" edges (midpoints at whole cells) and diagonal ones (half cells). A crack
// whose last broken boundary is vertical (a = n + 0.1 cells) starts to grow, at its next diagonal,
// near Griffith with the effective toughness; one whose last is a diagonal (a = n - 0.1) needs
// about 20-30% more. Under increasing load the first kind breaks one boundary and becomes the
// second, so sustained growth needs the higher stress. The test asserts the 15% bound on the first
// break of the first kind, a 35% guard on the second, and the sqrt(a) scaling with the
// finite-width factor taken out.
TEST(GriffithPlate, CrackStartsToGrowAtTheGriffithStressAndTwiceTheCrackAtOneOverRootTwo) {
  const int nz = 128, ny = 129;
  const double h = 1e-6;
  const Scene scene;
  const double e_plane = scene.glass.young_modulus / (1 - scene.glass.poisson_ratio * scene.glass.poisson_ratio);
  std::printf("Kuhn mesh 1 x %d x %d cells of %.1f um, plane strain, W = %.0f um\n", ny, nz, h * 1e6, nz * h * 1e6);
  std::printf(
      "a_um sigma_c_MPa griffith_MPa ratio ratio_width_corr ratio_eff_G tip_z_um tip_y_um residual roughness\n");
  std::vector<double> corrected, effective_ratio;
  for (double a_cells : {8.1, 16.2, 15.9}) {
    const double a = a_cells * h;
    double roughness = 0;
    PlateResult r = plate_first_break(nz, ny, h, a, &roughness);
    const double theory = std::sqrt(e_plane * scene.glass.fracture_energy / (kPi * a));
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
    effective_ratio.push_back(r.sigma_c / effective);
  }
  EXPECT_NEAR(effective_ratio[0], 1.0, 0.15);
  EXPECT_NEAR(effective_ratio[1], 1.0, 0.15);
  EXPECT_NEAR(effective_ratio[2], 1.0, 0.35);
  std::printf("sigma_c(2a) / sigma_c(a), finite width taken out = %.4f (1/sqrt(2) = 0.7071)\n",
              corrected[1] / corrected[0]);
  EXPECT_NEAR(corrected[1] / corrected[0], 1 / std::sqrt(2.0), 0.05 / std::sqrt(2.0));
}

}  // namespace
}  // namespace pdsfem

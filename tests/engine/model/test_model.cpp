// The discrete model: the barycentric dual reproduces linear-tet gradients, masses add up, the
// patch test holds, and the block schedule partitions the tets.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/box_model.h"
#include "model/barycentric_dual.h"
#include "physics/elastic_force.h"

namespace pdsfem {
namespace {

using testing::box_model;

// A jittered box so that tets are not all alike.
model::Model jittered_model(unsigned seed) {
  Mesh mesh = structured_box_mesh({3e-6, 2e-6, 2e-6}, {6, 4, 4});
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.12e-6, 0.12e-6);
  for (std::int64_t n = 0; n < mesh.node_count(); ++n) {
    auto interior = [&](double v, double hi) { return v > 1e-12 && v < hi - 1e-12; };
    if (interior(mesh.x[n], 3e-6)) mesh.x[n] += jitter(rng);
    if (interior(mesh.y[n], 2e-6)) mesh.y[n] += jitter(rng);
    if (interior(mesh.z[n], 2e-6)) mesh.z[n] += jitter(rng);
  }
  return model::build_model(Scene{}, mesh);
}

TEST(BarycentricDual, FacetVectorsReproduceLinearTetGradients) {
  model::Model m = jittered_model(1);
  double worst = 0;
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    double g[4][3];
    for (int a = 1; a < 4; ++a)
      for (int i = 0; i < 3; ++i) g[a][i] = m.grad[t].g[3 * (a - 1) + i];
    for (int i = 0; i < 3; ++i) g[0][i] = -(g[1][i] + g[2][i] + g[3][i]);
    // grad N_a = -(1/V) sum_b s_ab, with s_ab oriented from a to b.
    double from_facets[4][3] = {};
    for (int e = 0; e < 6; ++e) {
      int a = model::kTetEdges[e][0], b = model::kTetEdges[e][1];
      for (int i = 0; i < 3; ++i) {
        from_facets[a][i] -= m.facet_vector[6 * t + e][i] / m.grad[t].volume;
        from_facets[b][i] += m.facet_vector[6 * t + e][i] / m.grad[t].volume;
      }
    }
    double scale = std::abs(g[1][0]) + std::abs(g[1][1]) + std::abs(g[1][2]);
    for (int a = 0; a < 4; ++a)
      for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(from_facets[a][i] - g[a][i]) / scale);
  }
  EXPECT_LT(worst, 1e-12);
}

TEST(BarycentricDual, BoundaryAreaIsTheSumOfItsFacets) {
  model::Model m = jittered_model(2);
  ASSERT_EQ(m.edge_facet_begin.size(), m.edges.size() + 1);
  for (std::size_t e = 0; e < m.edges.size(); ++e) {
    double sum = 0;
    for (auto k = m.edge_facet_begin[e]; k < m.edge_facet_begin[e + 1]; ++k) {
      sum += m.facet_area[m.edge_facets[k]];
      EXPECT_EQ(m.tet_edge[m.edge_facets[k]], static_cast<std::int32_t>(e));
    }
    EXPECT_NEAR(sum, m.edge_area[e], 1e-14 * sum);
    EXPECT_LT(m.edges[e][0], m.edges[e][1]);
  }
}

// Each particle is a barycentric dual cell: it holds a quarter of every tet it is a corner of, so
// its lumped mass is rho sum V_t / 4 over those tets, and the masses add up to the plate's.
TEST(Model, LumpedMassOfEachNodeIsAQuarterOfItsTetsAndTheyAddUpToThePlate) {
  model::Model m = jittered_model(3);
  const double rho = Scene{}.glass.density;
  std::vector<double> expected(m.nodes, 0.0);
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (int k = 0; k < 4; ++k) expected[m.tets[t][k]] += 0.25 * rho * m.grad[t].volume;
  for (std::int64_t n = 0; n < m.nodes; ++n) ASSERT_NEAR(m.mass[n], expected[n], 1e-12 * expected[n]) << "node " << n;
  double plate = 3e-6 * 2e-6 * 2e-6 * rho;
  EXPECT_NEAR(m.total_mass(), plate, 1e-12 * plate);
}

TEST(Model, BlockScheduleCoversEveryTetOnceWithDisjointBlocks) {
  model::Model m = box_model({40e-6, 20e-6, 20e-6}, {40, 20, 20});
  ASSERT_GT(m.nodes, 4096 * 4);
  std::int64_t covered = 0;
  for (const auto& begins : m.schedule.level_block_begin) {
    for (std::size_t b = 0; b + 1 < begins.size(); ++b) {
      for (auto t = begins[b]; t < begins[b + 1]; ++t) ++covered;
    }
  }
  EXPECT_EQ(covered, static_cast<std::int64_t>(m.tets.size()));
  // Within a level, each node belongs to at most one block.
  for (std::size_t level = 0; level < m.schedule.level_block_begin.size(); ++level) {
    const auto& begins = m.schedule.level_block_begin[level];
    std::vector<std::int64_t> owner(m.nodes, -1);
    for (std::size_t b = 0; b + 1 < begins.size(); ++b)
      for (auto t = begins[b]; t < begins[b + 1]; ++t)
        for (int k = 0; k < 4; ++k) {
          auto& o = owner[m.tets[t][k]];
          ASSERT_TRUE(o == -1 || o == static_cast<std::int64_t>(b)) << "level " << level;
          o = static_cast<std::int64_t>(b);
        }
  }
}

// Patch test: u = A x + c gives the constant strain sym(A) in every tet, zero force on interior
// nodes, and boundary forces that add up to the traction sigma n times the face area.
TEST(PatchTest, AffineDisplacementGivesExactStrainAndNoInteriorForce) {
  model::Model m = jittered_model(4);
  const double a[3][3] = {{1e-3, 2e-4, -3e-4}, {5e-4, -2e-3, 1e-4}, {-1e-4, 3e-4, 7e-4}};
  std::vector<double> u(3 * m.nodes), f(3 * m.nodes);
  for (std::int64_t n = 0; n < m.nodes; ++n)
    for (int i = 0; i < 3; ++i)
      u[3 * n + i] =
          1e-9 + a[i][0] * m.position[3 * n] + a[i][1] * m.position[3 * n + 1] + a[i][2] * m.position[3 * n + 2];
  const double expected[6] = {a[0][0], a[1][1], a[2][2], a[1][2] + a[2][1], a[0][2] + a[2][0], a[0][1] + a[1][0]};
  for (std::size_t t = 0; t < m.tets.size(); ++t) {
    double eps[6];
    physics::tet_strain(m, static_cast<std::int64_t>(t), u.data(), eps);
    for (int k = 0; k < 6; ++k) ASSERT_NEAR(eps[k], expected[k], 1e-12 * 2e-3) << "tet " << t;
  }
  physics::elastic_forces(m, u.data(), f.data());
  // Stress of the patch.
  const auto& mat = m.material;
  double tr = a[0][0] + a[1][1] + a[2][2];
  double sigma[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) sigma[i][j] = mat.mu * (a[i][j] + a[j][i]) + (i == j ? mat.lambda * tr : 0);
  const double force_scale = 1e8 * 1e-6 * 1e-6;  // sigma ~ 1e8 Pa on faces of ~1 um^2
  double worst_interior = 0;
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    const double* p = &m.position[3 * n];
    bool boundary = false;
    for (int i = 0; i < 3; ++i) boundary |= std::abs(p[i]) < 1e-15 || std::abs(p[i] - m.box[i]) < 1e-15;
    if (!boundary) {
      for (int i = 0; i < 3; ++i) worst_interior = std::max(worst_interior, std::abs(f[3 * n + i]) / force_scale);
    }
  }
  // The boundary forces are the consistent tractions of sigma: for every linear field w,
  // sum_n f_n . w(x_n) = -integral sigma : grad w = -V sigma : grad w, so with w = x_j e_i:
  const double volume = m.box[0] * m.box[1] * m.box[2];
  double worst_traction = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double work = 0;
      for (std::int64_t n = 0; n < m.nodes; ++n) work += f[3 * n + i] * m.position[3 * n + j];
      worst_traction = std::max(worst_traction, std::abs(work + volume * sigma[i][j]) / (volume * 1e8));
    }
  std::printf("patch: interior force %.2e, traction work %.2e (relative to sigma ~ 1e8 Pa)\n", worst_interior,
              worst_traction);
  EXPECT_LT(worst_interior, 1e-12);
  EXPECT_LT(worst_traction, 1e-12);
}

}  // namespace
}  // namespace pdsfem

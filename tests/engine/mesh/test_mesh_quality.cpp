// The quality measures on tets whose shape is known, and the Hilbert curve behind the renumbering.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <set>

#include "mesh/quality.h"
#include "mesh/renumber.h"
#include "pdsfem/mesh.h"

namespace pdsfem {
namespace {

Mesh one_tet(std::array<std::array<double, 3>, 4> p) {
  Mesh m;
  for (auto& q : p) {
    m.x.push_back(q[0]);
    m.y.push_back(q[1]);
    m.z.push_back(q[2]);
  }
  m.tets.push_back({0, 1, 2, 3});
  m.box = {1, 1, 1};
  return m;
}

TEST(TetShape, RegularTetHasUnitRadiusRatioAndUnitFrequencyFactor) {
  const double r = 1 / std::sqrt(2.0);
  Mesh m = one_tet({{{1, 0, -r}, {-1, 0, -r}, {0, 1, r}, {0, -1, r}}});
  if (mesh_detail::tet_shape(m, m.tets[0]).volume < 0) std::swap(m.tets[0][2], m.tets[0][3]);
  auto s = mesh_detail::tet_shape(m, m.tets[0]);
  EXPECT_NEAR(s.radius_ratio, 1.0, 1e-12);
  EXPECT_NEAR(s.frequency_factor, 1.0, 1e-12);
  EXPECT_NEAR(s.min_dihedral * 180 / M_PI, std::acos(1.0 / 3) * 180 / M_PI, 1e-9);
  EXPECT_NEAR(s.max_dihedral, s.min_dihedral, 1e-12);
  EXPECT_NEAR(s.volume, 8 / (6 * std::sqrt(2.0)), 1e-12);  // edge 2
}

TEST(TetShape, SliverHasHugeFrequencyFactor) {
  // Four nearly coplanar nodes with unit edges: the sliver that sets a tiny time step.
  Mesh m = one_tet({{{0, 0, 0}, {1, 0, 0}, {1, 1, 1e-4}, {0, 1, 0}}});
  if (mesh_detail::tet_shape(m, m.tets[0]).volume < 0) std::swap(m.tets[0][2], m.tets[0][3]);
  auto s = mesh_detail::tet_shape(m, m.tets[0]);
  ASSERT_GT(s.volume, 0);
  EXPECT_LT(s.radius_ratio, kSliverRadiusRatio);
  EXPECT_GT(s.frequency_factor, 100);
}

TEST(MeasureQuality, KuhnBoxHasItsKnownAngles) {
  Mesh m = structured_box_mesh({1, 1, 1}, {3, 3, 3});
  MeshQuality q = measure_quality(m);
  EXPECT_NEAR(q.min_dihedral_deg, 45, 1e-9);
  EXPECT_NEAR(q.max_dihedral_deg, 90, 1e-9);
  EXPECT_NEAR(q.min_volume, 1.0 / 27 / 6, 1e-15);
  EXPECT_EQ(q.slivers, 0);
  EXPECT_GT(q.max_frequency_factor, 1);
  EXPECT_LT(q.max_frequency_factor, 2);
}

TEST(HilbertIndex, VisitsEveryCellOnceThroughFaceNeighbours) {
  const int bits = 3, n = 1 << bits;
  std::vector<std::array<int, 3>> at(n * n * n, {-1, -1, -1});
  for (int x = 0; x < n; ++x)
    for (int y = 0; y < n; ++y)
      for (int z = 0; z < n; ++z) {
        auto h = mesh_detail::hilbert_index(x, y, z, bits);
        ASSERT_LT(h, at.size());
        ASSERT_EQ(at[h][0], -1) << "index " << h << " used twice";
        at[h] = {x, y, z};
      }
  for (std::size_t h = 1; h < at.size(); ++h) {
    int step =
        std::abs(at[h][0] - at[h - 1][0]) + std::abs(at[h][1] - at[h - 1][1]) + std::abs(at[h][2] - at[h - 1][2]);
    EXPECT_EQ(step, 1) << "between curve positions " << h - 1 << " and " << h;
  }
}

}  // namespace
}  // namespace pdsfem

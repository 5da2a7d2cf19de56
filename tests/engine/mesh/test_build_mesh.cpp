// build_mesh on a small graded scene: determinism, the hull, orientation, spacing against the sizing
// function, node count against the estimate, quality bounds and renumbering locality.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

#include "engine/mesh/mesh_checks.h"
#include "engine/mesh/mesh_test_scenes.h"
#include "pdsfem/mesh.h"

namespace pdsfem {
namespace {

// The small scene's mesh, built once for the tests that only read it.
const Mesh& small_mesh(MeshStats* stats_out = nullptr) {
  static MeshStats stats;
  static Mesh mesh = [] {
    Result<Mesh> m = build_mesh(testing::small_mesh_scene(), &stats);
    if (!m) ADD_FAILURE() << m.status().to_string();
    return m ? *m : Mesh{};
  }();
  if (stats_out) *stats_out = stats;
  return mesh;
}

TEST(BuildMesh, SameSceneAndSeedGiveIdenticalBits) {
  Result<Mesh> again = build_mesh(testing::small_mesh_scene());
  ASSERT_TRUE(again) << again.status().to_string();
  const Mesh& m = small_mesh();
  EXPECT_TRUE(testing::same_coordinates(m, *again));
  EXPECT_TRUE(m.tets == again->tets);
}

TEST(BuildMesh, DifferentSeedGivesDifferentPoints) {
  Scene s = testing::small_mesh_scene();
  s.mesh.seed = 2;
  Result<Mesh> other = build_mesh(s);
  ASSERT_TRUE(other) << other.status().to_string();
  EXPECT_FALSE(testing::same_bits(small_mesh().x, other->x));
}

TEST(BuildMesh, HullIsExactlyTheBox) { testing::expect_hull_is_the_box(small_mesh()); }

TEST(BuildMesh, AllTetsArePositivelyOrientedAndSortedByLowestNode) {
  const Mesh& m = small_mesh();
  ASSERT_GT(m.tet_count(), 0);
  for (std::size_t i = 0; i < m.tets.size(); ++i) {
    const auto& t = m.tets[i];
    ASSERT_GT(testing::signed_volume(m, t), 0) << "tet " << i;
    ASSERT_EQ(t[0], *std::min_element(t.begin(), t.end())) << "tet " << i;
    if (i > 0) {
      ASSERT_LE(m.tets[i - 1][0], t[0]) << "tet " << i;
    }
  }
}

// Mean edge length over BCC spacing h: the BCC tet has four edges of sqrt(3)/2 a and two of a, with
// a = 2^(1/3) h, so the mean edge is 1.148 h.
constexpr double kBccMeanEdgePerSpacing = (4 * 0.8660254037844386 + 2) / 6 * 1.2599210498948732;

// Measured spacing over target spacing, averaged over the tets whose centroid is within `radius`
// of `centre`.
double spacing_ratio(const Scene& s, const Mesh& m, std::array<double, 3> centre, double r_min, double r_max) {
  double sum = 0;
  int count = 0;
  for (const auto& t : m.tets) {
    std::array<double, 3> g = {0, 0, 0};
    double edges = 0;
    for (int a = 0; a < 4; ++a) {
      g = {g[0] + m.x[t[a]] / 4, g[1] + m.y[t[a]] / 4, g[2] + m.z[t[a]] / 4};
      for (int b = a + 1; b < 4; ++b)
        edges += std::hypot(m.x[t[a]] - m.x[t[b]], m.y[t[a]] - m.y[t[b]], m.z[t[a]] - m.z[t[b]]);
    }
    double r = std::hypot(g[0] - centre[0], g[1] - centre[1], g[2] - centre[2]);
    if (r < r_min || r > r_max) continue;
    sum += edges / 6 / kBccMeanEdgePerSpacing / target_spacing(s, g);
    ++count;
  }
  EXPECT_GT(count, 100);
  return sum / count;
}

TEST(BuildMesh, SpacingNearAndFarFromImpactMatchesSizing) {
  Scene s = testing::small_mesh_scene();
  const Mesh& m = small_mesh();
  auto impact = impact_geometry(s).impact_point;
  double near = spacing_ratio(s, m, impact, 0, 0.75 * s.mesh.fine_radius);
  double coarse_from = s.mesh.fine_radius + (s.mesh.coarse_spacing - s.mesh.fine_spacing) / s.mesh.grading;
  double far = spacing_ratio(s, m, impact, coarse_from + 2 * s.mesh.coarse_spacing, 1);
  RecordProperty("near_spacing_ratio", std::to_string(near));
  RecordProperty("far_spacing_ratio", std::to_string(far));
  EXPECT_NEAR(near, 1.0, 0.25);
  EXPECT_NEAR(far, 1.0, 0.25);
}

TEST(BuildMesh, NodeCountIsNearTheEstimate) {
  MeshStats stats;
  const Mesh& m = small_mesh(&stats);
  double estimate = estimate_node_count(testing::small_mesh_scene());
  EXPECT_EQ(stats.estimated_nodes, estimate);
  EXPECT_LT(m.node_count(), 50000);
  EXPECT_NEAR(m.node_count() / estimate, 1.0, 0.3) << m.node_count() << " nodes, estimate " << estimate;
}

// Bounds measured on this scene (seeds 1..8, 38130 nodes), with a margin: the worst of them gave
// min dihedral 19.4 deg, max dihedral 149.4 deg, min radius ratio 0.364, max frequency factor 2.48
// (below the repair threshold 2.5), dt_ratio 1.91; 380-490 nodes repaired, 6983 frozen.
constexpr double kMeasuredMinDihedralDeg = 15;
constexpr double kMeasuredMaxDihedralDeg = 155;
constexpr double kMeasuredMinRadiusRatio = 0.3;
TEST(BuildMesh, QualityStaysWithinMeasuredBounds) {
  MeshStats stats;
  small_mesh(&stats);
  const MeshQuality& q = stats.quality;
  EXPECT_GT(q.min_dihedral_deg, kMeasuredMinDihedralDeg);
  EXPECT_LT(q.max_dihedral_deg, kMeasuredMaxDihedralDeg);
  EXPECT_GT(q.min_radius_ratio, kMeasuredMinRadiusRatio);
  EXPECT_LE(q.max_frequency_factor, kMaxFrequencyFactor);
  EXPECT_LE(q.dt_ratio, q.max_frequency_factor);
  EXPECT_EQ(stats.flat_hull_tets_removed, 0);
}

TEST(BuildMesh, RenumberingKeepsTetNodesClose) {
  const Mesh& m = small_mesh();
  std::vector<std::int32_t> perm(m.x.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937_64(7));
  double ours = 0, shuffled = 0;
  for (const auto& t : m.tets)
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) {
        ours += std::abs(t[a] - t[b]);
        shuffled += std::abs(perm[t[a]] - perm[t[b]]);
      }
  // Along a space-filling curve a tet's nodes are about n^(2/3) apart (760 on this mesh), against n/3
  // (12700) for a random numbering.
  EXPECT_LT(ours * 10, shuffled) << "mean |i-j| " << ours / (6.0 * m.tets.size()) << " vs "
                                 << shuffled / (6.0 * m.tets.size()) << " for a random numbering";
}

TEST(BuildMesh, BadSceneIsAnInvalidInputStatus) {
  Scene s = testing::small_mesh_scene();
  s.mesh.coarse_spacing = s.mesh.fine_spacing / 2;
  Result<Mesh> m = build_mesh(s);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.status().code(), ErrorCode::kInvalidInput);
  EXPECT_EQ(m.status().field(), "/mesh/coarse_spacing");
}

}  // namespace
}  // namespace pdsfem

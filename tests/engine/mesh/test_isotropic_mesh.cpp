// The isotropic generator (mesh.generator "isotropic", CGAL Mesh_3) on a small graded scene: the
// same bits from the same scene, a seed that changes the mesh, the hull exactly the box, tet shapes
// at least as good as the lattice's on about as many nodes, and what it is for: edges without the
// lattice's preferred directions, where the lattice generator's edges crowd onto them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <utility>

#include "engine/mesh/mesh_checks.h"
#include "engine/mesh/mesh_test_scenes.h"
#include "pdsfem/mesh.h"

namespace pdsfem {
namespace {

// The small test scene at twice its spacings: about 7k nodes, about 6 s to mesh.
Scene isotropic_scene() {
  Scene s = testing::scaled_mesh_scene(testing::small_mesh_scene(), 2.0);
  s.mesh.generator = MeshGenerator::kIsotropic;
  return s;
}

// The lattice generator's mesh of the same scene.
const Mesh& lattice(MeshStats* stats_out = nullptr) {
  static MeshStats stats;
  static Mesh mesh = [] {
    Scene s = isotropic_scene();
    s.mesh.generator = MeshGenerator::kLattice;
    Result<Mesh> m = build_mesh(s, &stats);
    if (!m) ADD_FAILURE() << m.status().to_string();
    return m ? *m : Mesh{};
  }();
  if (stats_out) *stats_out = stats;
  return mesh;
}

const Mesh& isotropic(MeshStats* stats_out = nullptr) {
  static MeshStats stats;
  static Mesh mesh = [] {
    Result<Mesh> m = build_mesh(isotropic_scene(), &stats);
    if (!m) ADD_FAILURE() << m.status().to_string();
    return m ? *m : Mesh{};
  }();
  if (stats_out) *stats_out = stats;
  return mesh;
}

// Share of the mesh's edges, among those with both ends at least `margin` inside every box face,
// whose direction lies within `degrees` of one of the BCC lattice's edge directions: the three
// <100> axes and the four <111> diagonals.
double share_on_lattice_directions(const Mesh& m, double margin, double degrees) {
  std::set<std::pair<std::int32_t, std::int32_t>> edges;
  for (const auto& t : m.tets)
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) edges.emplace(std::min(t[a], t[b]), std::max(t[a], t[b]));
  auto inside = [&](std::int32_t i) {
    const double p[3] = {m.x[i], m.y[i], m.z[i]};
    for (int d = 0; d < 3; ++d)
      if (p[d] < margin || p[d] > m.box[d] - margin) return false;
    return true;
  };
  const double s = 1 / std::sqrt(3.0);
  const double axes[7][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {s, s, s}, {s, s, -s}, {s, -s, s}, {-s, s, s}};
  const double cos_cap = std::cos(degrees * M_PI / 180);
  std::size_t counted = 0, aligned = 0;
  for (const auto& [i, j] : edges) {
    if (!inside(i) || !inside(j)) continue;
    double e[3] = {m.x[j] - m.x[i], m.y[j] - m.y[i], m.z[j] - m.z[i]};
    const double len = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    bool on = false;
    for (const auto& a : axes) on = on || std::abs(e[0] * a[0] + e[1] * a[1] + e[2] * a[2]) / len >= cos_cap;
    ++counted;
    aligned += on ? 1 : 0;
  }
  EXPECT_GT(counted, 1000u);
  return static_cast<double>(aligned) / static_cast<double>(counted);
}

TEST(IsotropicMesh, SameSceneAndSeedGiveIdenticalBits) {
  Result<Mesh> again = build_mesh(isotropic_scene());
  ASSERT_TRUE(again) << again.status().to_string();
  const Mesh& m = isotropic();
  EXPECT_TRUE(testing::same_coordinates(m, *again));
  EXPECT_TRUE(m.tets == again->tets);
}

// Not one bit somewhere: the seeded starting points change the refinement everywhere, so most
// interior nodes of one seed's mesh are nowhere in the other's (the box's edges, protected by a
// deterministic walk, may keep theirs).
TEST(IsotropicMesh, DifferentSeedGivesADifferentMeshThroughout) {
  Scene s = isotropic_scene();
  s.mesh.seed = 2;
  Result<Mesh> other = build_mesh(s);
  ASSERT_TRUE(other) << other.status().to_string();
  const Mesh& m = isotropic();
  std::set<std::array<double, 3>> theirs;
  for (std::int64_t i = 0; i < other->node_count(); ++i) theirs.insert({other->x[i], other->y[i], other->z[i]});
  std::int64_t interior = 0, shared = 0;
  for (std::int64_t i = 0; i < m.node_count(); ++i) {
    if (m.x[i] == 0 || m.x[i] == m.box[0] || m.y[i] == 0 || m.y[i] == m.box[1] || m.z[i] == 0 || m.z[i] == m.box[2])
      continue;
    ++interior;
    shared += theirs.count({m.x[i], m.y[i], m.z[i]});
  }
  ASSERT_GT(interior, 1000);
  EXPECT_LT(static_cast<double>(shared) / static_cast<double>(interior), 0.05) << shared << " of " << interior;
}

TEST(IsotropicMesh, HullIsExactlyTheBox) {
  const Mesh& m = isotropic();
  ASSERT_GT(m.node_count(), 0);
  testing::expect_hull_is_the_box(m);
  for (const auto& t : m.tets) EXPECT_GT(testing::signed_volume(m, t), 0);
}

// The perturber and exuder aim every tet at a smallest dihedral angle of 25 degrees, which puts the
// worst frequency factor under the lattice's sliver-repair threshold of 2.5 (the jittered lattice's
// worst on the study's row scene is 2.49, the isotropic mesh's 2.1; docs/fracture.md section 39),
// on about as many nodes as the lattice spends on the same spacing.
TEST(IsotropicMesh, ShapesUnderTheLatticesRepairThresholdOnAboutAsManyNodes) {
  MeshStats stats, lattice_stats;
  const Mesh& m = isotropic(&stats);
  lattice(&lattice_stats);
  ASSERT_GT(m.node_count(), 0);
  EXPECT_LE(stats.quality.max_frequency_factor, 2.5);
  EXPECT_GE(stats.quality.min_dihedral_deg, 24.0);
  EXPECT_NEAR(static_cast<double>(stats.nodes) / static_cast<double>(lattice_stats.nodes), 1.0, 0.3)
      << stats.nodes << " nodes against the lattice's " << lattice_stats.nodes;
}

// What the generator is for (docs/fracture.md section 38): the lattice's edges lie on its <100> and
// <111> directions, whose planes the cracks follow. Within 5 degrees of those seven axes lies 2.7%
// of the sphere of directions; the jittered lattice puts most of its edges there, the isotropic
// mesh no more than chance does.
TEST(IsotropicMesh, EdgesHaveNoPreferredDirections) {
  const double margin = 2 * isotropic_scene().mesh.coarse_spacing;
  const double chance = 14 * 2 * M_PI * (1 - std::cos(5 * M_PI / 180)) / (4 * M_PI);
  const double on_lattice = share_on_lattice_directions(lattice(), margin, 5);
  const double on_isotropic = share_on_lattice_directions(isotropic(), margin, 5);
  EXPECT_GT(on_lattice, 10 * chance) << "lattice " << on_lattice;
  EXPECT_LT(on_isotropic, 1.5 * chance) << "isotropic " << on_isotropic << ", chance " << chance;
}

TEST(IsotropicMesh, RefusesAJitterItCannotApply) {
  Scene s = isotropic_scene();
  s.mesh.jitter = 0.3;
  Result<Mesh> m = build_mesh(s);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.status().field(), "/mesh/jitter");
}

}  // namespace
}  // namespace pdsfem

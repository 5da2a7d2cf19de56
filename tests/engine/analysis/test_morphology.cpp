// The morphology rules on synthetic crack sets with known answers (docs/morphology.md): a ring, a
// cone, nested cones, radial cracks, a penny, a detached chip; and the edge cases of no cracks and
// of every boundary broken.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "analysis/morphology.h"
#include "synthetic_cracks.h"

namespace pdsfem {
namespace {

using testing::break_chip;
using testing::break_cone;
using testing::break_crossing;
using testing::break_radial;
using testing::Plate;
using testing::Polar;
using testing::synthetic_plate;

constexpr double um = 1e-6;

analysis::Morphology analyse(const Plate& p) { return analysis::analyse_morphology(p.model, p.broken, p.frame); }

TEST(Morphology, NoBrokenBoundaryIsClassNoneWithOneBody) {
  Plate p = synthetic_plate(20 * um);
  const analysis::Morphology m = analyse(p);
  EXPECT_EQ(m.crack_class, "none");
  EXPECT_EQ(m.broken_boundaries, 0);
  EXPECT_EQ(m.fragments, 0);
  EXPECT_FALSE(m.chip.exists || m.ring.exists || m.cone.exists || m.radial || m.side || m.penny || m.multiple_cones);
  EXPECT_NEAR(m.main_body_volume, 41 * 20 * 41 * um * um * um, 1e-6 * m.main_body_volume);
  const nlohmann::json j = analysis::morphology_to_json(m);
  EXPECT_EQ(j["class"], "none");
  EXPECT_EQ(j["fragments"]["count"], 0);
}

TEST(Morphology, ShallowRingIsClassRingWithItsRadiusAndClosed) {
  Plate p = synthetic_plate(20 * um);
  break_crossing(
      p, [](const Polar& q) { return q.r - 6; }, [](const Polar& q) { return q.depth <= 1.0; });
  const analysis::Morphology m = analyse(p);
  EXPECT_EQ(m.crack_class, "ring");
  EXPECT_TRUE(m.ring.exists);
  EXPECT_NEAR(m.ring.radius, 6 * um, 0.5 * um);
  EXPECT_TRUE(m.ring.closed);
  EXPECT_FALSE(m.ring.cut_by_wall);
  EXPECT_TRUE(m.surface_only);
  EXPECT_FALSE(m.cone.exists || m.radial || m.penny || m.chip.exists || m.side);
  EXPECT_NEAR(m.spacing, 1 * um, 0.01 * um);
}

TEST(Morphology, RingCutByTheChippingWallIsAnOpenArc) {
  Plate p = synthetic_plate(3 * um);
  break_crossing(
      p, [](const Polar& q) { return q.r - 6; }, [](const Polar& q) { return q.depth <= 1.0; });
  const analysis::Morphology m = analyse(p);
  EXPECT_EQ(m.crack_class, "ring");
  EXPECT_TRUE(m.ring.cut_by_wall);
  // Inside the plate the circle spans 180 + 2 asin(d / r) = 240 degrees.
  EXPECT_NEAR(m.ring.available_arc_deg, 240, 20);
  EXPECT_LT(m.ring.arc_deg, 300);
  EXPECT_TRUE(m.side);  // the ring meets the chipping wall
}

// Beside the chipping wall a small circle round the impact point has the most arc inside the plate,
// and few bins to fill: a few broken boundaries there once made "the ring" (0.8-3.6 um in the row's
// 200-500 m/s runs, inside the contact). The ring is the band holding the most crack.
TEST(Morphology, AFewFacetsRoundTheImpactPointAreNotTheRing) {
  Plate p = synthetic_plate(2 * um);
  break_crossing(
      p, [](const Polar& q) { return q.r - 8; }, [](const Polar& q) { return q.depth <= 1.0; });
  break_crossing(
      p, [](const Polar& q) { return q.r - 1.5; }, [](const Polar& q) { return q.depth <= 0.5; });
  const analysis::Morphology m = analyse(p);
  EXPECT_TRUE(m.ring.exists);
  EXPECT_NEAR(m.ring.radius, 8 * um, 0.6 * um);
  EXPECT_TRUE(m.ring.cut_by_wall);
}

TEST(Morphology, ConeCrackGivesItsFlankAngleDepthAndSurfaceRing) {
  Plate p = synthetic_plate(20 * um);
  break_cone(p, 5, 30, 8);
  const analysis::Morphology m = analyse(p);
  EXPECT_EQ(m.crack_class, "cone");
  ASSERT_TRUE(m.cone.exists);
  EXPECT_EQ(m.cone.count, 1);
  EXPECT_FALSE(m.multiple_cones);
  EXPECT_NEAR(m.cone.angle_deg, 30, 5);
  EXPECT_NEAR(m.cone.depth, 8 * um, 1.0 * um);
  EXPECT_NEAR(m.cone.surface_radius, 5 * um, 1.0 * um);
  EXPECT_TRUE(m.ring.exists);
  EXPECT_NEAR(m.ring.radius, 5 * um, 1.0 * um);
  EXPECT_FALSE(m.surface_only || m.penny || m.radial || m.chip.exists);
}

TEST(Morphology, SteepConeAt60DegreesIsMeasured) {
  Plate p = synthetic_plate(20 * um);
  break_cone(p, 4, 60, 10);
  const analysis::Morphology m = analyse(p);
  EXPECT_EQ(m.crack_class, "cone");
  EXPECT_NEAR(m.cone.angle_deg, 60, 6);
}

TEST(Morphology, TwoNestedConesSetMultipleCones) {
  Plate p = synthetic_plate(20 * um);
  break_cone(p, 3, 35, 5);
  break_cone(p, 12, 35, 5);
  const analysis::Morphology m = analyse(p);
  EXPECT_EQ(m.crack_class, "cone");
  EXPECT_EQ(m.cone.count, 2);
  EXPECT_TRUE(m.multiple_cones);
  EXPECT_NEAR(m.cone.angle_deg, 35, 6);
}

// The radial cracks found lie at these azimuths (deg, ascending in [0, 360)), within 5 degrees.
void expect_radials_at(const analysis::Morphology& m, const std::vector<double>& expected) {
  ASSERT_EQ(m.radials.count, static_cast<int>(expected.size()));
  std::vector<double> az = m.radials.azimuth_deg;
  for (double& a : az) a = std::fmod(a + 360, 360);
  std::sort(az.begin(), az.end());
  for (std::size_t i = 0; i < az.size(); ++i) EXPECT_NEAR(az[i], expected[i], 5) << "radial crack " << i;
}

TEST(Morphology, RadialCracksFromTheRingAreCountedByAzimuth) {
  Plate p = synthetic_plate(20 * um);
  break_crossing(
      p, [](const Polar& q) { return q.r - 4; }, [](const Polar& q) { return q.depth <= 1.0; });
  for (double theta : {10.0, 130.0, 250.0}) break_radial(p, theta, 4, 15, 2);
  const analysis::Morphology m = analyse(p);
  EXPECT_EQ(m.crack_class, "ring");
  EXPECT_TRUE(m.radial);
  expect_radials_at(m, {10, 130, 250});
}

// Surface cracks at every azimuth outside the ring (concentric rings, as the row's 400-500 m/s runs
// leave) once merged the radial cracks with them into one group too wide to be a crack; the radial
// rule now joins only facets whose fitted plane holds the load axis (docs/fracture.md section 40).
// The radials start 3 um (more than the normal fit's 2.5 h) outside the last ring: nearer, a facet's
// neighbours would span both cracks and fit no plane.
TEST(Morphology, RadialCracksBeyondConcentricRingsAreFound) {
  Plate p = synthetic_plate(20 * um);
  for (double r : {4.0, 6.0, 8.0})
    break_crossing(
        p, [r](const Polar& q) { return q.r - r; }, [](const Polar& q) { return q.depth <= 1.0; });
  for (double theta : {10.0, 130.0, 250.0}) break_radial(p, theta, 11, 19, 4);
  const analysis::Morphology m = analyse(p);
  EXPECT_TRUE(m.ring.exists);
  expect_radials_at(m, {10, 130, 250});
  ASSERT_EQ(m.radials.length.size(), 3u);
  // Centroid to centroid: the facets at the crack's two ends lie inside it.
  for (double length : m.radials.length) EXPECT_NEAR(length, 7 * um, 1 * um);
  // Where each starts: its innermost facet's distance along it, half a cell past r = 11 um.
  ASSERT_EQ(m.radials.inner_radius.size(), 3u);
  for (double r : m.radials.inner_radius) EXPECT_NEAR(r, 11.5 * um, 0.75 * um);
}

// Beside the chipping wall a ring's end that runs off along the wall passes the radial rules; it
// is counted as wall-parallel, not radial (the study's radial cracks run perpendicular to the
// wall). A radial crack perpendicular to the wall, beside it, is still one.
TEST(Morphology, ACrackAlongTheChippingWallIsWallParallelNotRadial) {
  Plate p = synthetic_plate(2 * um);
  break_crossing(
      p, [](const Polar& q) { return q.r - 4; }, [](const Polar& q) { return q.depth <= 1.0; });
  break_radial(p, -10, 7, 17, 4);  // 3.2-5.0 um from the wall, 10 um long
  break_radial(p, -90, 7, 17, 4);
  const analysis::Morphology m = analyse(p);
  expect_radials_at(m, {270});
  EXPECT_EQ(m.radials.wall_parallel, 1);
}

// Concentric rings: a band can hold two of them, and the ring's radius must still lie on one (its
// band's own mean would lie between them); and rings are no radial cracks.
TEST(Morphology, ConcentricRingsGiveARadiusOnOneOfThemAndNoRadialCrack) {
  Plate p = synthetic_plate(20 * um);
  const std::vector<double> radii = {4.0, 7.0, 9.0, 12.0};
  for (double r : radii)
    break_crossing(
        p, [r](const Polar& q) { return q.r - r; }, [](const Polar& q) { return q.depth <= 1.0; });
  const analysis::Morphology m = analyse(p);
  EXPECT_TRUE(m.ring.exists);
  double nearest = INFINITY;
  for (double r : radii) nearest = std::min(nearest, std::abs(m.ring.radius / um - r));
  EXPECT_LT(nearest, 0.5) << "ring radius " << m.ring.radius / um << " um lies between the rings";
  EXPECT_FALSE(m.radial);
  EXPECT_EQ(m.radials.count, 0);
}

// A strip of broken cells (debris, every boundary in it broken) reaching out from the ring is a
// volume, not a crack plane, though it is as long and as narrow as a radial crack: of its surface
// facets, those whose normal is tangential fit no plane, and those that fit one (its floor and
// walls' corners) are not tangential.
TEST(Morphology, ARadialStripOfDebrisIsNoRadialCrack) {
  Plate p = synthetic_plate(20 * um);
  break_crossing(
      p, [](const Polar& q) { return q.r - 4; }, [](const Polar& q) { return q.depth <= 1.0; });
  const double th = 250 * std::numbers::pi / 180;
  const auto in_strip = [th](const Polar& q) {
    const double along = q.dx * std::cos(th) + q.dz * std::sin(th), across = -q.dx * std::sin(th) + q.dz * std::cos(th);
    return along >= 6 && along <= 16 && std::abs(across) <= 1.6 && q.depth <= 1.6;
  };
  const auto& m0 = p.model;
  for (std::size_t e = 0; e < m0.edges.size(); ++e) {
    const double* a = &m0.position[3 * m0.edges[e][0]];
    const double* b = &m0.position[3 * m0.edges[e][1]];
    if (in_strip(testing::polar(p, a)) || in_strip(testing::polar(p, b))) p.broken[e] = 1;
  }
  const analysis::Morphology m = analyse(p);
  EXPECT_FALSE(m.radial);
  EXPECT_EQ(m.radials.count, 0);
}

TEST(Morphology, PlanarPennyThroughTheLoadAxisIsFound) {
  Plate p = synthetic_plate(20 * um);
  // The plane x = X/2 (between two node layers) inside a disc of radius 5 um centred 8 um deep.
  break_crossing(
      p, [](const Polar& q) { return q.dx; }, [](const Polar& q) { return std::hypot(q.depth - 8, q.dz) <= 5; });
  const analysis::Morphology m = analyse(p);
  EXPECT_TRUE(m.penny);
  EXPECT_NEAR(std::fmod(m.penny_crack.normal_azimuth_deg + 360, 180), 0, 5);  // normal along x
  EXPECT_NEAR(m.penny_crack.depth_top, 3 * um, 1 * um);
  EXPECT_NEAR(m.penny_crack.depth_bottom, 13 * um, 1 * um);
  EXPECT_NEAR(m.penny_crack.width, 10 * um, 1.5 * um);
  EXPECT_EQ(m.crack_class, "surface");  // no ring, cone or chip: see docs/morphology.md
  EXPECT_FALSE(m.surface_only || m.cone.exists || m.ring.exists || m.radial);
}

TEST(Morphology, DetachedChipAtTheWallGivesItsScarWidthAndHeight) {
  Plate p = synthetic_plate(4 * um);
  const std::vector<bool> inside = break_chip(p, 6, 4, 5);
  const analysis::Morphology m = analyse(p);
  EXPECT_EQ(m.crack_class, "chip");
  ASSERT_TRUE(m.chip.exists);
  EXPECT_EQ(m.fragments, 1);
  EXPECT_EQ(m.chip.pieces, 1);
  // The scar's outline lies between the last chip particle and the first one outside: within one
  // spacing of the ellipse's axes, 2a = 12 um wide and b = 4 um high.
  EXPECT_NEAR(m.chip.width, 12 * um, 1 * um);
  EXPECT_NEAR(m.chip.height, 4 * um, 1 * um);
  EXPECT_NEAR(m.chip_width_over_d, 3, 0.25);
  EXPECT_NEAR(m.chip_height_over_d, 1, 0.25);
  // Volume: the particles' cells, about a quarter of the ellipsoid (4/3 pi abc / 4).
  EXPECT_NEAR(m.chip.volume / (std::numbers::pi * 6 * 4 * 5 / 3 * um * um * um), 1, 0.3);
  EXPECT_TRUE(m.side);
  const nlohmann::json j = analysis::morphology_to_json(m);
  EXPECT_EQ(j["chip"]["exists"], true);
  EXPECT_NEAR(j["chip"]["W_over_d"].get<double>(), 3, 0.25);
  EXPECT_EQ(j["fragments"]["count"], 1);
  EXPECT_EQ(j["fragments"]["largest"][0]["touches_chipping_wall"], true);
}

TEST(Morphology, DetachedPieceAwayFromTheWallIsAFragmentNotAChip) {
  Plate p = synthetic_plate(20 * um);
  // A block of 4 x 4 x 4 particles in the middle of the plate, cut free on all sides.
  std::vector<bool> inside(static_cast<std::size_t>(p.model.nodes));
  for (std::int64_t n = 0; n < p.model.nodes; ++n) {
    const double* x = &p.model.position[3 * n];
    inside[n] = x[0] > 9.5e-6 && x[0] < 13.5e-6 && x[1] > 4.5e-6 && x[1] < 8.5e-6 && x[2] > 9.5e-6 && x[2] < 13.5e-6;
  }
  for (std::size_t e = 0; e < p.model.edges.size(); ++e)
    if (inside[p.model.edges[e][0]] != inside[p.model.edges[e][1]]) p.broken[e] = 1;
  const analysis::Morphology m = analyse(p);
  EXPECT_EQ(m.fragments, 1);
  EXPECT_FALSE(m.chip.exists);
  ASSERT_EQ(m.largest_fragments.size(), 1u);
  EXPECT_EQ(m.largest_fragments[0].nodes, 64);
  EXPECT_NEAR(m.largest_fragments[0].volume, 64 * um * um * um, 1e-3 * um * um * um);  // 4^3 interior cells
}

TEST(Morphology, EveryBoundaryBrokenGivesAShatteredResultWithoutCrashing) {
  Plate p = synthetic_plate(4 * um);
  std::fill(p.broken.begin(), p.broken.end(), 1);
  const analysis::Morphology m = analyse(p);
  EXPECT_TRUE(m.shattered);
  EXPECT_EQ(m.fragments, p.model.nodes - 1);  // every particle on its own
  EXPECT_FALSE(m.chip.exists);                // single particles are debris, not a chip
  EXPECT_EQ(m.broken_boundaries, static_cast<std::int64_t>(p.model.edges.size()));
  double area = 0;
  for (double a : p.model.edge_area) area += a;
  EXPECT_NEAR(m.broken_area, area, 1e-9 * area);
  const std::string cls = m.crack_class;
  EXPECT_TRUE(cls == "surface" || cls == "ring" || cls == "cone") << cls;
  EXPECT_NO_THROW((void)analysis::morphology_to_json(m).dump());
}

// Regression (issue: 4-6-particle debris at the wall counted as a chip). A piece of 2 x 2 x 2
// particles cut free at the corner of the top face and the chipping wall is debris: a chip is at
// least max(d / 2, 3 h) across.
TEST(Morphology, SmallPieceAtTheWallIsDebrisNotAChip) {
  Plate p = synthetic_plate(1 * um);
  std::vector<bool> inside(static_cast<std::size_t>(p.model.nodes));
  for (std::int64_t n = 0; n < p.model.nodes; ++n) {
    const double* x = &p.model.position[3 * n];
    inside[n] = std::abs(x[0] - 20.5e-6) < 1.2e-6 && x[1] > 18.5e-6 && x[2] > 39.5e-6;
  }
  for (std::size_t e = 0; e < p.model.edges.size(); ++e)
    if (inside[p.model.edges[e][0]] != inside[p.model.edges[e][1]]) p.broken[e] = 1;
  const analysis::Morphology m = analyse(p);
  EXPECT_EQ(m.fragments, 1);
  ASSERT_EQ(m.largest_fragments.size(), 1u);
  EXPECT_TRUE(m.largest_fragments[0].touches_chipping_wall && m.largest_fragments[0].touches_top_face);
  EXPECT_FALSE(m.chip.exists);
  EXPECT_NE(m.crack_class, "chip");
  EXPECT_EQ(m.debris.count, 1);
  EXPECT_EQ(m.debris.particles, m.largest_fragments[0].nodes);
  EXPECT_NEAR(m.debris.volume, m.largest_fragments[0].volume, 1e-12 * m.debris.volume);
  EXPECT_EQ(m.debris.coarse_count, 0);  // cells of the crack's own spacing: not graded ones
  EXPECT_EQ(m.debris.coarse_volume, 0.0);
}

// The sheet measure tells a crack surface from a volume of broken cells: a cone flank counts about
// 2, every boundary broken within a ball of radius 9 h counts 2.41 (box counting between 2 and
// 4 h reads a volume of this size below 3, so the measure compares, it does not give a true
// dimension; docs/fracture.md).
TEST(Morphology, SheetDimensionIsAboutTwoForAConeAndHigherForABrokenVolume) {
  Plate cone = synthetic_plate(20 * um);
  break_cone(cone, 4, 30, 10);
  const double d_cone = analyse(cone).sheet_dimension;
  Plate ball = synthetic_plate(20 * um);
  for (std::size_t e = 0; e < ball.model.edges.size(); ++e) {
    const double* a = &ball.model.position[3 * ball.model.edges[e][0]];
    double r2 = 0;
    for (int i = 0; i < 3; ++i) r2 += std::pow(a[i] - ball.frame.point[i] + (i == 1 ? 10e-6 : 0), 2);
    ball.broken[e] = r2 < 9e-6 * 9e-6;
  }
  const analysis::Morphology m = analyse(ball);
  std::printf("sheet dimension: cone %.2f, broken ball %.2f; crushed zone %lld boundaries, %.1f um^3, %.1f um deep\n",
              d_cone, m.sheet_dimension, static_cast<long long>(m.crushed.boundaries), m.crushed.volume * 1e18,
              m.crushed.depth * 1e6);
  EXPECT_NEAR(d_cone, 2.0, 0.3);
  EXPECT_GT(m.sheet_dimension, 2.35);  // measured 2.41
  // The ball lies under the contact (3 um radius here): its damage there is a crushed zone.
  EXPECT_GT(m.crushed.boundaries, 0);
  EXPECT_GT(m.crushed.depth, 8e-6);
}

// The labels follow the broken set: every particle inside the cut-out chip is in fragment 1, every
// other in the main body 0 (the larger), each fragment's volume is that of its particles.
TEST(Fragments, LabelsFollowTheBrokenSetWithTheMainBodyFirst) {
  Plate p = synthetic_plate(4 * um);
  const std::vector<bool> inside = break_chip(p, 6, 4, 5);
  const analysis::Fragments a = analysis::find_fragments(p.model, p.broken);
  ASSERT_EQ(a.list.size(), 2u);
  std::int64_t chip_nodes = 0;
  for (std::int64_t n = 0; n < p.model.nodes; ++n) {
    ASSERT_EQ(a.component[n], inside[n] ? 1 : 0) << "node " << n;
    chip_nodes += inside[n];
  }
  EXPECT_EQ(a.list[1].nodes, chip_nodes);
  EXPECT_GT(chip_nodes, 0);
  EXPECT_GT(a.list[0].volume, a.list[1].volume);
  EXPECT_EQ(a.list[0].first_node, 0);
  double total = 0;
  for (const auto& f : a.list) total += f.volume;
  EXPECT_NEAR(total, 41 * 20 * 41 * um * um * um, 1e-6 * total);
}

}  // namespace
}  // namespace pdsfem

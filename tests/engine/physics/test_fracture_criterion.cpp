// The break criterion under homogeneous fields, through the engine's own Fracture stage: glass
// breaks in mode I on planes normal to the largest principal stress, shear alone does not break
// it, and a crack away from other cracks starts at a stress that does not depend on the mesh
// (the coupled stress-and-energy criterion), where the energy condition alone falls as h^-1/2.
//
// Mesh: the engine's default jittered lattice (build_mesh with fine = coarse spacing) in an 8 um
// cube, so the meshes at different spacings are not scaled copies of each other. The first-break
// stress is found by bisection on the amplitude of a frozen affine displacement field: the
// smallest amplitude at which Fracture::break_boundaries breaks a boundary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <utility>

#include "engine/cell_splits.h"
#include "model/model.h"
#include "pdsfem/mesh.h"
#include "physics/fracture.h"
#include "physics/griffith.h"

namespace pdsfem {
namespace {

constexpr double kSide = 8e-6;

model::Model jittered_cube(double spacing) {
  Scene s;
  s.plate.size = {kSide, kSide, kSide};
  s.mesh.fine_spacing = spacing;
  s.mesh.coarse_spacing = spacing;
  Result<Mesh> mesh = build_mesh(s);
  EXPECT_TRUE(mesh.is_ok()) << mesh.status().to_string();
  return model::build_model(s, *mesh);
}

// The engine's defaults for the glass of Table 1 (what a scene gets), nucleation anywhere.
physics::FractureSettings default_settings() {
  const Scene scene;
  physics::FractureSettings f;
  f.fracture_energy = scene.glass.fracture_energy;
  f.release = scene.fracture.release;
  f.compression_test = scene.fracture.compression_test;
  f.tensile_strength = scene.glass.tensile_strength;
  return f;
}

// Displacement of a field whose stress is the symmetric tensor sum_k sigma_k d_k (x) d_k (unit,
// orthogonal d_k) per pascal of `scale`: strain = ((1 + nu) sigma - nu tr(sigma) I) / E.
using Field = std::function<void(const double x[3], double scale, double u[3])>;

Field principal_field(const std::array<std::array<double, 3>, 3>& d, const std::array<double, 3>& sigma) {
  const Scene scene;
  const double E = scene.glass.young_modulus, nu = scene.glass.poisson_ratio;
  const double trace = sigma[0] + sigma[1] + sigma[2];
  return [=](const double x[3], double scale, double u[3]) {
    u[0] = u[1] = u[2] = 0;
    for (int k = 0; k < 3; ++k) {
      const double strain = scale * ((1 + nu) * sigma[k] - nu * trace) / E;
      const double along = d[k][0] * x[0] + d[k][1] * x[1] + d[k][2] * x[2];
      for (int i = 0; i < 3; ++i) u[i] += strain * along * d[k][i];
    }
  };
}

const double kR = std::sqrt(0.5);
const std::array<std::array<double, 3>, 3> kAxes = {{{kR, kR, 0}, {kR, -kR, 0}, {0, 0, 1}}};

struct FirstBreak {
  double scale = 0;                 // Pa of the field's largest principal stress
  std::vector<std::int32_t> order;  // boundaries broken just above it
};

// Breaks of the field at `scale` on a fresh copy of the model.
std::vector<std::int32_t> breaks_at(const model::Model& m, const Field& field, double scale,
                                    const physics::FractureSettings& settings) {
  model::Model copy = m;
  std::vector<double> u(3 * copy.nodes);
  for (std::int64_t n = 0; n < copy.nodes; ++n) field(&copy.position[3 * n], scale, &u[3 * n]);
  physics::Fracture fracture(copy, settings);
  std::vector<std::uint8_t> broken(copy.edges.size(), 0);
  std::vector<std::int32_t> order;
  fracture.break_boundaries(u.data(), broken, 1, order);
  return order;
}

FirstBreak first_break(const model::Model& m, const Field& field, const physics::FractureSettings& settings) {
  double lo = 0, hi = 1e8;
  while (breaks_at(m, field, hi, settings).empty()) hi *= 2;
  for (int i = 0; i < 40 && hi - lo > 1e-5 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (breaks_at(m, field, mid, settings).empty() ? lo : hi) = mid;
  }
  return {hi, breaks_at(m, field, hi * 1.02, settings)};
}

double alignment(const model::Model& m, std::int32_t edge, const std::array<double, 3>& d) {
  const auto& n = m.edge_normal[edge];
  return std::abs(n[0] * d[0] + n[1] * d[1] + n[2] * d[2]);
}

// With the coupled criterion (default) and with the energy condition alone (what crack-front
// boundaries obey), the opening releases ("principal", the default, and "mode_I") break a
// pure-shear field on the planes facing sigma_1 at the uniaxial stress; the whole release
// ("total") lets shear break boundaries earlier, at other orientations.
TEST(FractureCriterion, PureShearBreaksPlanesNormalToTheLargestPrincipalStressAtTheTensileStress) {
  const model::Model m = jittered_cube(1e-6);
  const Field uniaxial = principal_field(kAxes, {1, 0, 0});
  const Field shear = principal_field(kAxes, {1, -1, 0});
  for (double strength : {Scene{}.glass.tensile_strength, 0.0}) {
    for (ReleaseMode release : {ReleaseMode::kPrincipal, ReleaseMode::kModeI, ReleaseMode::kTotal}) {
      physics::FractureSettings s = default_settings();
      s.release = release;
      s.tensile_strength = strength;
      const FirstBreak uni = first_break(m, uniaxial, s), sh = first_break(m, shear, s);
      double aligned = 0;
      for (std::int32_t e : sh.order) aligned += alignment(m, e, kAxes[0]) >= 0.8 ? 1 : 0;
      aligned /= static_cast<double>(sh.order.size());
      std::printf(
          "strength %.1f GPa, %s: first break, uniaxial %.3f GPa, pure shear sigma_1 %.3f GPa (ratio %.3f); "
          "%zu breaks at 1.02x, %.0f%% within 37 deg of sigma_1\n",
          strength * 1e-9, release_mode_name(release), uni.scale * 1e-9, sh.scale * 1e-9, sh.scale / uni.scale,
          sh.order.size(), 100 * aligned);
      if (release != ReleaseMode::kTotal) {
        EXPECT_NEAR(sh.scale / uni.scale, 1.0, 0.15);
        EXPECT_EQ(aligned, 1.0) << "a boundary not facing sigma_1 broke under shear";
        // Shear below the uniaxial first-break stress breaks nothing.
        EXPECT_TRUE(breaks_at(m, shear, 0.85 * uni.scale, s).empty());
      } else if (strength == 0) {
        // The test can tell the two apart: shear alone breaks a boundary that does not face sigma_1.
        EXPECT_LT(aligned, 1.0);
        EXPECT_LT(sh.scale / uni.scale, 0.9);
      }
    }
  }
}

// The mixed-mode rule G_I / G_c + (dW - G_I) / G_IIc (glass.shear_fracture_energy) spans the two
// releases it sits between: with G_IIc = G_c it is the whole release, and as G_IIc grows it
// becomes the opening release alone. Pure shear, energy condition alone (what front boundaries
// obey), where the two releases differ (the test above).
TEST(FractureCriterion, MixedModeRuleRunsFromTheWholeReleaseToTheOpeningRelease) {
  const model::Model m = jittered_cube(1e-6);
  const Field shear = principal_field(kAxes, {1, -1, 0});
  physics::FractureSettings s = default_settings();
  s.tensile_strength = 0;
  s.release = ReleaseMode::kTotal;
  const FirstBreak total = first_break(m, shear, s);
  s.release = ReleaseMode::kPrincipal;
  const FirstBreak opening = first_break(m, shear, s);
  ASSERT_LT(total.scale, 0.95 * opening.scale) << "the field does not tell the two releases apart";
  double previous = 0;
  for (double factor : {1.0, 1.5, 3.0, 1e6}) {
    s.shear_fracture_energy = factor * s.fracture_energy;
    const FirstBreak mixed = first_break(m, shear, s);
    std::printf("G_IIc = %g G_c: pure shear first break at sigma_1 %.4f GPa (whole release %.4f, opening %.4f)\n",
                factor, mixed.scale * 1e-9, total.scale * 1e-9, opening.scale * 1e-9);
    if (factor == 1.0) {
      EXPECT_NEAR(mixed.scale / total.scale, 1.0, 1e-4);
      EXPECT_EQ(mixed.order, total.order);
    }
    if (factor == 1e6) {
      EXPECT_NEAR(mixed.scale / opening.scale, 1.0, 1e-4);
      EXPECT_EQ(mixed.order, opening.order);
    }
    EXPECT_GE(mixed.scale, previous * (1 - 1e-4)) << "a larger G_IIc must not break shear earlier";
    EXPECT_LE(mixed.scale, opening.scale * (1 + 1e-4));
    previous = mixed.scale;
  }
}

// Between the ends, the first break is the rule's own: every release term is quadratic in the
// field's amplitude, so from each boundary's whole release dW and opening release G_I at 1 GPa the
// amplitude at which G_I / G_c + (dW - G_I) / G_IIc (G_I at least 0) and dW / G_c both reach A
// follows in closed form; the smallest over the boundaries must be where the stage first breaks.
TEST(FractureCriterion, MixedModeRuleFirstBreaksWhereItsFormulaSays) {
  const model::Model m = jittered_cube(1e-6);
  const Field shear = principal_field(kAxes, {1, -1, 0});
  physics::FractureSettings s = default_settings();
  s.tensile_strength = 0;
  const double reference = 1e9;
  std::vector<double> u(3 * m.nodes);
  for (std::int64_t n = 0; n < m.nodes; ++n) shear(&m.position[3 * n], reference, &u[3 * n]);
  s.release = ReleaseMode::kTotal;
  const double total = first_break(m, shear, s).scale;
  s.release = ReleaseMode::kPrincipal;
  const double opening = first_break(m, shear, s).scale;
  for (double factor : {1.05, 1.2}) {
    double predicted = std::numeric_limits<double>::infinity();
    for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e) {
      const physics::BoundaryRelease r = physics::boundary_release(m, u.data(), e);
      if (r.opening <= 0 || r.tension <= 0) continue;  // the compression tests, signs fixed by the field
      const double needed = s.fracture_energy * m.edge_area[e];
      const double mode_one = std::max(physics::principal_release(m, r, e, u.data()), 0.0);
      const double mixed = mode_one / needed + (r.released - mode_one) / (factor * needed);
      if (mixed <= 0 || r.released <= 0) continue;
      predicted = std::min(predicted, reference * std::sqrt(std::max(1 / mixed, needed / r.released)));
    }
    s.shear_fracture_energy = factor * s.fracture_energy;
    const double measured = first_break(m, shear, s).scale;
    std::printf("G_IIc = %g G_c: first break at %.5f GPa, the formula %.5f GPa (ends %.5f, %.5f)\n", factor,
                measured * 1e-9, predicted * 1e-9, total * 1e-9, opening * 1e-9);
    EXPECT_NEAR(measured / predicted, 1.0, 1e-4);
    EXPECT_GT(measured, total * 1.001) << "not between the ends: the test would not tell the rule apart";
    EXPECT_LT(measured, opening * 0.999) << "not between the ends: the test would not tell the rule apart";
  }
}

// The first-break stress of a uniform uniaxial tension at four spacings: within 10% with the
// coupled criterion; the energy condition alone scales as h^-1/2 (about 2x from 2 to 0.5 um).
TEST(FractureCriterion, FirstBreakStressOfUniformTensionDoesNotDependOnTheMesh) {
  const Field tension = principal_field({{{0, 1, 0}, {1, 0, 0}, {0, 0, 1}}}, {1, 0, 0});
  std::vector<double> coupled, energy;
  for (double h : {2e-6, 1e-6, 0.75e-6, 0.5e-6}) {
    const model::Model m = jittered_cube(h);
    physics::FractureSettings s = default_settings();
    coupled.push_back(first_break(m, tension, s).scale);
    s.tensile_strength = 0;
    energy.push_back(first_break(m, tension, s).scale);
    std::printf("h = %.2f um (%lld nodes): first break %.3f GPa coupled, %.3f GPa by the energy condition alone\n",
                h * 1e6, static_cast<long long>(m.nodes), coupled.back() * 1e-9, energy.back() * 1e-9);
  }
  const auto [lo, hi] = std::minmax_element(coupled.begin(), coupled.end());
  EXPECT_LE(*hi / *lo, 1.10);
  EXPECT_NEAR(energy.back() / energy.front(), 2.0, 0.3) << "the energy condition alone should go as h^-1/2";
}

// Bending about z plus a twist of curvature k: tension grows towards y = 0, compression towards
// y = side.
void bending_field(const model::Model& m, double k, std::vector<double>& u) {
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    const double* x = &m.position[3 * n];
    u[3 * n] = -k * x[0] * (x[1] - 0.5 * kSide) + 0.2 * k * x[1] * x[2];
    u[3 * n + 1] = 0.5 * k * x[0] * x[0];
    u[3 * n + 2] = -0.2 * k * x[1] * x[0];
  }
}

// The breaks of a field on a fresh copy of the model, set by fill(copy, step, u) for steps
// 1..steps; each step's outcome goes to `seen`.
std::vector<std::int32_t> field_breaks(const model::Model& m, const physics::FractureSettings& s, int steps,
                                       const std::function<void(const model::Model&, int, std::vector<double>&)>& fill,
                                       const std::function<void(const physics::BreakOutcome&)>& seen) {
  model::Model copy = m;
  physics::Fracture fracture(copy, s);
  std::vector<std::uint8_t> broken(copy.edges.size(), 0);
  std::vector<std::int32_t> order;
  std::vector<double> u(3 * copy.nodes);
  for (int step = 1; step <= steps; ++step) {
    fill(copy, step, u);
    seen(fracture.break_boundaries(u.data(), broken, step, order));
  }
  return order;
}

// The bending field at curvature(step).
std::vector<std::int32_t> bending_breaks(const model::Model& m, const physics::FractureSettings& s, int steps,
                                         const std::function<double(int)>& curvature,
                                         const std::function<void(const physics::BreakOutcome&)>& seen) {
  return field_breaks(
      m, s, steps,
      [&](const model::Model& copy, int step, std::vector<double>& u) { bending_field(copy, curvature(step), u); },
      seen);
}

// The nucleation filter (tets whose stress bound is below the weakest strength of their boundaries
// are skipped) gives exactly the breaks of evaluating every boundary, over several steps of a
// growing non-uniform field with Weibull strengths, while skipping most tets. Also with cracks
// allowed to start only within a ball inside the cube, whose fronts then grow out of it: there the
// step's stress pass does not cover the front's tets, which its candidates must book themselves.
TEST(FractureCriterion, NucleationFilterGivesTheSameBreaksAsEvaluatingEveryBoundary) {
  const model::Model m = jittered_cube(1e-6);
  for (double radius : {std::numeric_limits<double>::infinity(), 0.3 * kSide}) {
    std::vector<std::vector<std::int32_t>> orders;
    std::int64_t flagged = 0, skipped_possible = 0;
    for (bool unfiltered : {false, true}) {
      physics::FractureSettings s = default_settings();
      s.weibull_modulus = 6;
      s.unfiltered_nucleation = unfiltered;
      s.impact_point = {0.5 * kSide, 0.3 * kSide, 0.5 * kSide};
      s.nucleation_radius = radius;
      orders.push_back(bending_breaks(
          m, s, 6, [](int step) { return 1.2e-2 * step / kSide; },
          [&](const physics::BreakOutcome& out) {
            if (!unfiltered) flagged += out.flagged_tets, skipped_possible += static_cast<std::int64_t>(m.tets.size());
          }));
    }
    std::int64_t outside = 0;  // breaks beyond the radius: grown by a front that left the ball
    for (std::int32_t e : orders[0]) {
      double d2 = 0;
      for (int i = 0; i < 3; ++i) {
        const double mid = 0.5 * (m.position[3 * m.edges[e][0] + i] + m.position[3 * m.edges[e][1] + i]);
        d2 += (mid - (i == 1 ? 0.3 : 0.5) * kSide) * (mid - (i == 1 ? 0.3 : 0.5) * kSide);
      }
      outside += d2 > radius * radius;
    }
    std::printf("radius %g m: %zu breaks (%lld outside it); the filter passed %lld of %lld tet-steps\n", radius,
                orders[0].size(), static_cast<long long>(outside), static_cast<long long>(flagged),
                static_cast<long long>(skipped_possible));
    EXPECT_GT(orders[0].size(), 20u);
    EXPECT_EQ(orders[0], orders[1]);
    EXPECT_LT(flagged, skipped_possible / 2);
    if (std::isfinite(radius)) {
      EXPECT_GT(outside, 20);
    }
  }
}

// The candidates' shortcuts give exactly the breaks of computing every candidate's release, in the
// growing field above: the release bound (a boundary whose tets hold less strain energy than G_c A
// cannot pass), which settles the candidates near its neutral plane (a real crack's relaxed wake
// is where it settles most: bench_fracture), the opening's sign from a boundary's two nodes, which
// refuses the closing half of the bent beam before any tet is read, and the exact opening,
// tension and strength terms before the release.
TEST(FractureCriterion, ReleaseBoundGivesTheSameBreaksAsComputingEveryRelease) {
  const model::Model m = jittered_cube(1e-6);
  std::vector<std::vector<std::int32_t>> orders;
  std::int64_t bounded = 0, evaluated = 0, closing = 0;
  for (bool unbounded : {false, true}) {
    physics::FractureSettings s = default_settings();
    s.unbounded_release = unbounded;
    orders.push_back(bending_breaks(
        m, s, 8, [](int step) { return 1.2e-2 * std::min(step, 5) / kSide; },
        [&](const physics::BreakOutcome& out) {
          if (unbounded) {
            EXPECT_EQ(out.bounded, 0);
            EXPECT_EQ(out.closing, 0);
          } else {
            bounded += out.bounded, evaluated += out.evaluated, closing += out.closing;
          }
        }));
  }
  std::printf("%zu breaks; of %lld evaluations the bound settled %lld and the opening's sign %lld\n", orders[0].size(),
              static_cast<long long>(evaluated), static_cast<long long>(bounded), static_cast<long long>(closing));
  EXPECT_GT(orders[0].size(), 20u);
  EXPECT_EQ(orders[0], orders[1]);
  EXPECT_GT(bounded, 50);
  EXPECT_GT(closing, 50);
}

// The crack front is kept in edge order by a merge each step (for memory locality): whatever
// broke and joined in between, it holds each intact boundary that shares a tet with a broken one
// exactly once, its sorted prefix is sorted and covers what was there before the step's breaks,
// and a front rebuilt from the break log (a resume) holds the same boundaries and breaks the same.
TEST(FractureCriterion, FrontHoldsEachIntactNeighbourOfABreakOnce) {
  const model::Model intact = jittered_cube(1e-6);
  model::Model m = intact;
  physics::Fracture fracture(m, default_settings());
  std::vector<std::uint8_t> broken(m.edges.size(), 0);
  std::vector<std::int32_t> order;
  std::vector<std::int64_t> break_step;
  std::vector<double> u(3 * m.nodes);
  // The intact boundaries of a front, sorted, after checking that none is there twice.
  const auto intact_of = [&](std::vector<std::int32_t> front) {
    std::sort(front.begin(), front.end());
    EXPECT_EQ(std::adjacent_find(front.begin(), front.end()), front.end()) << "a boundary twice";
    front.erase(std::remove_if(front.begin(), front.end(), [&](std::int32_t id) { return broken[id] != 0; }),
                front.end());
    return front;
  };
  std::size_t checked = 0, merged = 0;
  for (int step = 1; step <= 8; ++step) {
    bending_field(m, 1.2e-2 * std::min(step, 5) / kSide, u);
    const std::size_t before = order.size();
    fracture.break_boundaries(u.data(), broken, step, order);
    break_step.resize(order.size(), step);
    std::vector<std::int32_t> want;
    std::vector<std::uint8_t> expected(m.edges.size(), 0);
    for (std::int32_t edge : order)
      for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1]; ++k)
        for (int e = 0; e < 6; ++e) {
          const std::int32_t id = m.tet_edge[6 * (m.edge_facets[k] / 6) + e];
          if (!broken[id]) expected[id] = 1;
        }
    for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e)
      if (expected[e]) want.push_back(e);
    EXPECT_EQ(intact_of(fracture.front()), want) << "step " << step;
    // What joined during this step's breaks is after the prefix; the prefix is sorted.
    const auto& front = fracture.front();
    const auto prefix = front.begin() + static_cast<std::ptrdiff_t>(fracture.front_sorted_size());
    EXPECT_TRUE(std::is_sorted(front.begin(), prefix)) << "step " << step;
    if (order.size() == before) {
      EXPECT_EQ(prefix, front.end()) << "nothing joined, step " << step;
    }
    checked += want.size();
    merged += fracture.front_sorted_size();
  }
  std::printf("%zu breaks; %zu front entries checked, %zu in sorted prefixes\n", order.size(), checked, merged);
  EXPECT_GT(order.size(), 20u);
  EXPECT_GT(merged, 1000u);

  // A resume: the model as built, the broken set and the log.
  model::Model again = intact;
  physics::Fracture resumed(again, default_settings());
  resumed.restore(broken, break_step, order);
  EXPECT_EQ(intact_of(resumed.front()), intact_of(fracture.front()));
  std::vector<std::uint8_t> broken_again = broken;
  std::vector<std::int32_t> order_again = order;
  for (int step = 9; step <= 11; ++step) {
    fracture.break_boundaries(u.data(), broken, step, order);
    resumed.break_boundaries(u.data(), broken_again, step, order_again);
    EXPECT_EQ(order_again, order) << "step " << step;
    EXPECT_TRUE(std::is_sorted(resumed.front().begin(),
                               resumed.front().begin() + static_cast<std::ptrdiff_t>(resumed.front_sorted_size())));
  }
}

// Every criterion the engine offers, not only the default: the step's shortcuts (the nucleation
// filter, the opening's sign, the cheap terms and the release bound) give exactly the breaks of
// evaluating every nucleating boundary's whole release, for each release mode, compression test,
// strength (energy alone, one strength, Weibull strengths) and front reach, in two fields that grow
// over five steps and hold for three more (so fronts grow into boundaries evaluated before): the
// bending field, and a shear under strong compression (principal stresses S, 0 and -3 S, with S up
// to 1.8 GPa), where boundaries open under compressive normal stress, so the two compression tests
// break differently. The speed issue asks this of whatever criterion the fracture issue lands.
TEST(FractureCriterion, EveryCriterionBreaksTheSameWithAndWithoutTheShortcuts) {
  const model::Model m = jittered_cube(1e-6);
  const Scene scene;
  const Field compressed_shear = principal_field(kAxes, {1, 0, -3});
  auto bending = [](const model::Model& copy, int step, std::vector<double>& u) {
    bending_field(copy, 1.2e-2 * std::min(step, 5) / kSide, u);
  };
  auto squeezed = [&](const model::Model& copy, int step, std::vector<double>& u) {
    const double scale = 0.36e9 * std::min(step, 5);
    for (std::int64_t n = 0; n < copy.nodes; ++n) compressed_shear(&copy.position[3 * n], scale, &u[3 * n]);
  };
  int combinations = 0;
  std::size_t total_breaks = 0;
  std::vector<std::int32_t> by_opening, by_normal_stress;  // energy alone, principal, edge, squeezed
  for (int field = 0; field < 2; ++field)
    for (auto [release, shear_factor] : {std::pair{ReleaseMode::kPrincipal, 0.0}, std::pair{ReleaseMode::kModeI, 0.0},
                                         std::pair{ReleaseMode::kTotal, 0.0}, std::pair{ReleaseMode::kPrincipal, 2.0}})
      for (CompressionTest compression : {CompressionTest::kNormalStress, CompressionTest::kOpening})
        for (double weibull : {-1.0, 0.0, 6.0})  // -1: energy alone (no strength)
          for (FrontReach reach : {FrontReach::kEdge, FrontReach::kNodes}) {
            std::vector<std::vector<std::int32_t>> orders;
            std::int64_t flagged = 0, bounded = 0, closing = 0;
            for (bool exhaustive : {false, true}) {
              physics::FractureSettings s = default_settings();
              s.release = release;
              s.shear_fracture_energy = shear_factor * s.fracture_energy;  // 0: the opening alone
              s.compression_test = compression;
              s.tensile_strength = weibull < 0 ? 0 : scene.glass.tensile_strength;
              s.weibull_modulus = std::max(weibull, 0.0);
              s.front_reach = reach;
              s.impact_point = {0.5 * kSide, 0.3 * kSide, 0.5 * kSide};
              s.nucleation_radius = 0.35 * kSide;
              s.unfiltered_nucleation = exhaustive;
              s.unbounded_release = exhaustive;
              orders.push_back(field_breaks(
                  m, s, 8,
                  field == 0 ? std::function<void(const model::Model&, int, std::vector<double>&)>(bending) : squeezed,
                  [&](const physics::BreakOutcome& out) {
                    if (!exhaustive) flagged += out.flagged_tets, bounded += out.bounded, closing += out.closing;
                  }));
            }
            if (field == 1 && weibull < 0 && release == ReleaseMode::kPrincipal && shear_factor == 0 &&
                reach == FrontReach::kEdge)
              (compression == CompressionTest::kOpening ? by_opening : by_normal_stress) = orders[0];
            char what[200];
            std::snprintf(what, sizeof what, "%s: release %s%s, compression test %s, %s, front reach %s",
                          field == 0 ? "bending" : "squeezed", release_mode_name(release),
                          shear_factor > 0 ? " with G_IIc = 2 G_c" : "", compression_test_name(compression),
                          weibull < 0    ? "energy alone"
                          : weibull == 0 ? "one strength"
                                         : "Weibull strengths",
                          front_reach_name(reach));
            std::printf("%s: %zu breaks; %lld tets flagged, %lld candidates bounded, %lld closing\n", what,
                        orders[0].size(), static_cast<long long>(flagged), static_cast<long long>(bounded),
                        static_cast<long long>(closing));
            // A comparison of nothing would prove nothing. One strength with the one-tet front nucleates
            // only a few boundaries in the squeezed field (2 with the mode-I release).
            EXPECT_GT(orders[0].size(), field == 0 ? 20u : 0u) << what;
            total_breaks += orders[0].size();
            EXPECT_EQ(orders[0], orders[1]) << what;
            EXPECT_GT(bounded + closing, 0) << what << ": the shortcuts were not exercised";
            ++combinations;
          }
  std::printf("%d comparisons, %zu breaks\n", combinations, total_breaks);
  EXPECT_EQ(combinations, 96);
  EXPECT_GT(total_breaks, 10000u);
  EXPECT_NE(by_opening, by_normal_stress) << "the squeezed field should tell the compression tests apart";
}

// Whether boundary `edge` reaches a free face of the cube, found from the tets rather than the
// engine's rule: the edge is a side of a tet face whose three nodes lie on the top y = side or on
// the chipping wall z = side (a triangle of the free surface), so its dual facet meets that face.
bool on_free_face(const model::Model& m, std::int32_t edge) {
  auto on = [&](std::int32_t n, int axis) { return std::abs(m.position[3 * n + axis] - kSide) <= 1e-9 * kSide; };
  for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1]; ++k) {
    const auto& tet = m.tets[m.edge_facets[k] / 6];
    for (int skip = 0; skip < 4; ++skip) {  // the face opposite corner `skip`
      bool holds_edge = true;
      for (std::int32_t end : m.edges[edge])
        holds_edge = holds_edge && std::find(tet.begin(), tet.end(), end) != tet.end() && tet[skip] != end;
      if (!holds_edge) continue;
      for (int axis : {1, 2}) {
        bool flat = true;
        for (int c = 0; c < 4; ++c) flat = flat && (c == skip || on(tet[c], axis));
        if (flat) return true;
      }
    }
  }
  return false;
}

// glass.interior_strength: under a uniform tension the first cracks start at the free faces, at
// about the one-strength stress and below the interior's strength; with one strength they also
// start inside (so the test tells the rule apart).
TEST(FractureCriterion, AStrongerInteriorStartsCracksAtTheFreeFaces) {
  const model::Model m = jittered_cube(1e-6);
  const Field tension = principal_field({{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, {1, 0, 0});
  physics::FractureSettings s = default_settings();
  const FirstBreak one = first_break(m, tension, s);
  s.interior_strength = 3 * s.tensile_strength;
  const FirstBreak flawed = first_break(m, tension, s);
  auto inside = [&](const std::vector<std::int32_t>& order) {
    return std::count_if(order.begin(), order.end(), [&](std::int32_t e) { return !on_free_face(m, e); });
  };
  std::printf(
      "one strength: first break at %.4f GPa, %zu boundaries just above it (%td inside); stronger "
      "interior: %.4f GPa, %zu (%td inside)\n",
      one.scale * 1e-9, one.order.size(), inside(one.order), flawed.scale * 1e-9, flawed.order.size(),
      inside(flawed.order));
  ASSERT_FALSE(flawed.order.empty());
  EXPECT_GT(inside(one.order), 0) << "with one strength cracks should start inside too";
  EXPECT_EQ(inside(flawed.order), 0) << "a crack started inside below the interior strength";
  EXPECT_LT(flawed.scale, 1.25 * one.scale);
  EXPECT_LT(flawed.scale, 0.5 * s.interior_strength);
}

// Away from the free faces (nucleation confined to the cube's middle) a crack starts at the
// interior strength: twice the strength, twice the first-break stress, while the energy condition
// does not bind. Under Weibull strengths the interior's draws are the same draws, scaled, and the
// free faces' are untouched.
TEST(FractureCriterion, InsideACrackStartsAtTheInteriorStrength) {
  const model::Model m = jittered_cube(1e-6);
  const Field tension = principal_field({{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, {1, 0, 0});
  physics::FractureSettings s = default_settings();
  s.impact_point = {0.5 * kSide, 0.5 * kSide, 0.5 * kSide};
  s.nucleation_radius = 0.25 * kSide;
  const double one = first_break(m, tension, s).scale;
  s.interior_strength = 2 * s.tensile_strength;
  const FirstBreak inner = first_break(m, tension, s);
  std::printf("first break inside at %.5f GPa, %.5f GPa with twice the strength\n", one * 1e-9, inner.scale * 1e-9);
  EXPECT_NEAR(inner.scale / one, 2.0, 1e-3);
  EXPECT_FALSE(inner.order.empty());

  s.weibull_modulus = 6;
  model::Model a = m, b = m;
  const physics::Fracture stronger(a, s);
  s.interior_strength = 0;
  const physics::Fracture uniform(b, s);
  std::int64_t faces = 0, differ = 0;
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e) {
    const double expected = (on_free_face(m, e) ? 1 : 2) * uniform.strength(e);
    faces += on_free_face(m, e);
    differ += stronger.strength(e) != expected;
  }
  std::printf("Weibull strengths: %lld of %zu boundaries on a free face, %lld not as expected\n",
              static_cast<long long>(faces), m.edges.size(), static_cast<long long>(differ));
  EXPECT_GT(faces, 100);
  EXPECT_EQ(differ, 0);
}

// fracture.branching: a bending field grown past the first cracks shatters cells when any break may
// pass (faces with three broken edges, tets with six), none of either under "no_junctions", and no
// shattered tet under "no_shattered_tets", which still lets faces close (so the two rules differ)
// and refuses only a tet's sixth boundary (tets with five broken remain); a branch ratio of 1
// refuses nothing (every break that passes has a ratio of at least 1).
TEST(FractureCriterion, BranchingRulesKeepTheCellsTheyPromise) {
  const model::Model m = jittered_cube(1e-6);
  auto run = [&](Branching rule, double ratio) {
    physics::FractureSettings s = default_settings();
    s.branching = rule;
    s.branch_ratio = ratio;
    return bending_breaks(
        m, s, 8, [](int step) { return 3e-2 * step / kSide; }, [](const physics::BreakOutcome&) {});
  };
  const double never = std::numeric_limits<double>::infinity();
  const std::vector<std::int32_t> free = run(Branching::kFree, never);
  const std::vector<std::int32_t> sheets = run(Branching::kNoJunctions, never);
  const std::vector<std::int32_t> whole = run(Branching::kNoShatteredTets, never);
  auto splits = [&](const std::vector<std::int32_t>& order) {
    std::vector<std::uint8_t> broken(m.edges.size(), 0);
    for (std::int32_t e : order) broken[e] = 1;
    return testing::cell_splits(m, broken);
  };
  const testing::CellSplits f = splits(free), j = splits(sheets), w = splits(whole);
  std::printf(
      "free: %zu breaks, %lld closed faces, %lld shattered tets; no_junctions: %zu, %lld, %lld; "
      "no_shattered_tets: %zu, %lld, %lld, and %lld tets with five broken boundaries\n",
      free.size(), static_cast<long long>(f.closed_faces), static_cast<long long>(f.shattered_tets), sheets.size(),
      static_cast<long long>(j.closed_faces), static_cast<long long>(j.shattered_tets), whole.size(),
      static_cast<long long>(w.closed_faces), static_cast<long long>(w.shattered_tets),
      static_cast<long long>(w.tets_one_short));
  EXPECT_GT(f.closed_faces, 0) << "the field should branch cracks without a rule, or the test tells nothing";
  EXPECT_GT(f.shattered_tets, 0) << "the field should shatter tets without a rule, or the test tells nothing";
  EXPECT_GT(sheets.size(), 20u);
  EXPECT_EQ(j.closed_faces, 0);
  EXPECT_EQ(j.shattered_tets, 0);
  EXPECT_GT(whole.size(), sheets.size());
  EXPECT_EQ(w.shattered_tets, 0);
  EXPECT_GT(w.tets_one_short, 0) << "no_shattered_tets refuses only a tet's sixth boundary, not its fifth";
  EXPECT_GT(w.closed_faces, 0);
  EXPECT_EQ(run(Branching::kNoJunctions, 1.0), free);
  EXPECT_EQ(run(Branching::kNoShatteredTets, 1.0), free);
}

}  // namespace
}  // namespace pdsfem

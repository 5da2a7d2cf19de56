// Breaking dual boundaries: the released energy formula against the energy difference, rigid
// motions after breaks, a box cut in two, compression, the break order's independence of threads,
// and crack-face collisions.
#include <gtest/gtest.h>
#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/box_model.h"
#include "engine/parallel_paths.h"
#include "integrate/scheme.h"
#include "integrate/stable_dt.h"
#include "integrate/stepper.h"
#include "physics/elastic_force.h"
#include "physics/fracture.h"
#include "physics/griffith.h"

namespace pdsfem {
namespace {

constexpr double kCell = 1e-6;

// Settings of the energy criterion alone (whole release, no strength, no crack-speed limit), with
// nucleation everywhere (`anywhere`) or only from crack fronts: what these tests were written for.
physics::FractureSettings energy_settings(double fracture_energy, bool anywhere, ContactModel collisions,
                                          double restitution) {
  physics::FractureSettings s;
  s.fracture_energy = fracture_energy;
  s.release = ReleaseMode::kTotal;
  s.collision_model = collisions;
  s.restitution = restitution;
  s.closed_faces = ClosedFaces::kCollide;  // the collision tests: the study's exchange
  s.impact_point = {-1, -1, -1};
  s.nucleation_radius = anywhere ? std::numeric_limits<double>::infinity() : 0.0;
  return s;
}

// A smooth, non-affine displacement field of about 1e-3 strain, the same for every call.
std::vector<double> wavy_field(const model::Model& m) {
  std::vector<double> u(3 * m.nodes);
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    const double x = m.position[3 * n] / m.box[0], y = m.position[3 * n + 1] / m.box[1],
                 z = m.position[3 * n + 2] / m.box[2];
    u[3 * n] = 1e-3 * kCell * (3 * x + std::sin(5 * y + 1) + 2 * x * z);
    u[3 * n + 1] = 1e-3 * kCell * (2 * y * y + std::cos(4 * x - 2 * z));
    u[3 * n + 2] = 1e-3 * kCell * (std::sin(3 * x * y) - z);
  }
  return u;
}

double energy_around(const model::Model& m, std::int32_t edge, const double* u) {
  double w = 0;
  for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1]; ++k)
    w += physics::tet_strain_energy(m, m.edge_facets[k] / 6, u);
  return w;
}

void break_edge(model::Model& m, std::vector<std::uint8_t>& broken, std::int32_t edge) {
  broken[edge] = 1;
  for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1]; ++k)
    physics::set_broken_tet_gradient(m, broken, m.edge_facets[k] / 6);
}

// Edges crossing the plane y = y_cut (between two node layers).
std::vector<std::int32_t> edges_crossing(const model::Model& m, double y_cut) {
  std::vector<std::int32_t> out;
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e) {
    double ya = m.position[3 * m.edges[e][0] + 1], yb = m.position[3 * m.edges[e][1] + 1];
    if ((ya - y_cut) * (yb - y_cut) < 0) out.push_back(e);
  }
  return out;
}

// The smallest normal gap (u_b - u_a).n over the boundaries crossing y = y_cut.
double smallest_gap(const model::Model& m, double y_cut, const std::vector<double>& u) {
  double smallest = std::numeric_limits<double>::infinity();
  for (std::int32_t e : edges_crossing(m, y_cut)) {
    const auto n = physics::boundary_normal(m, e);
    double gap = 0;
    for (int i = 0; i < 3; ++i) gap += (u[3 * m.edges[e][1] + i] - u[3 * m.edges[e][0] + i]) * n[i];
    smallest = std::min(smallest, gap);
  }
  return smallest;
}

TEST(Griffith, BrokenBoundaryReleasesExactlyTheFrozenStrainEnergy) {
  model::Model m = testing::box_model({6 * kCell, 5 * kCell, 4 * kCell}, {6, 5, 4});
  std::vector<double> u = wavy_field(m);
  std::vector<std::uint8_t> broken(m.edges.size(), 0);
  std::vector<physics::BoundaryRelease> swept;
  physics::all_boundary_releases(m, u.data(), swept);
  // Break a chain of boundaries, some sharing tets with earlier breaks, so the formula is also
  // checked on gradients that earlier breaks have changed.
  int checked = 0;
  double worst = 0;
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); e += 7) {
    const physics::BoundaryRelease predicted = physics::boundary_release(m, u.data(), e);
    if (checked < 5) {  // the sweep agrees with the gather bit for bit (before any break)
      EXPECT_EQ(predicted.released, swept[e].released);
      EXPECT_EQ(predicted.opening, swept[e].opening);
      EXPECT_EQ(predicted.tension, swept[e].tension);
    }
    const double before = energy_around(m, e, u.data());
    const double total_before = physics::strain_energy(m, u.data());
    break_edge(m, broken, e);
    const double after = energy_around(m, e, u.data());
    const double total_after = physics::strain_energy(m, u.data());
    const double err = std::abs((before - after) - predicted.released) / std::abs(predicted.released);
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-12) << "edge " << e << " predicted " << predicted.released << " J, actual " << before - after;
    EXPECT_NEAR(total_before - total_after, predicted.released, 1e-8 * total_before);
    ++checked;
  }
  std::printf("%d breaks: worst relative error of the released energy %.2e\n", checked, worst);
  EXPECT_GT(checked, 50);
}

// A 6 x 5 x 4 cell box under wavy_field with every `every`-th boundary broken: tets of intact and
// of broken gradients side by side.
struct BrokenBox {
  model::Model model;
  std::vector<double> u;
  std::vector<std::uint8_t> broken;
};
BrokenBox broken_box(std::int32_t every) {
  BrokenBox b{testing::box_model({6 * kCell, 5 * kCell, 4 * kCell}, {6, 5, 4}), {}, {}};
  b.u = wavy_field(b.model);
  b.broken.assign(b.model.edges.size(), 0);
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(b.model.edges.size()); e += every)
    break_edge(b.model, b.broken, e);
  return b;
}

// The per-step stress cache gives the gather's release bit for bit, also on tets whose gradients
// breaks have changed, and the release bound lies above every boundary's release as computed,
// also where a crack has opened far beyond the strain of the field (large |[u]|).
TEST(Griffith, StressCacheGivesTheGatherBitsAndTheReleaseBoundHoldsEverywhere) {
  BrokenBox box = broken_box(11);
  model::Model& m = box.model;
  std::vector<double>& u = box.u;
  std::vector<std::uint8_t>& broken = box.broken;
  // Open the broken boundaries' second particles by 100x the field's displacement.
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); e += 11)
    for (int i = 0; i < 3; ++i) u[3 * m.edges[e][1] + i] *= 100;
  const std::vector<physics::ReleaseBoundTerms> terms = physics::release_bound_terms(m);
  physics::TetStressCache cache;
  cache.begin_step(static_cast<std::int64_t>(m.tets.size()));
  std::int64_t checked = 0, below = 0;
  double tightest = std::numeric_limits<double>::infinity();
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e) {
    if (broken[e]) continue;
    physics::want_boundary_tets(m, e, cache);
    cache.compute_wanted(m, u.data());
    const physics::BoundaryRelease gather = physics::boundary_release(m, u.data(), e);
    const physics::BoundaryRelease cached = physics::boundary_release(m, u.data(), e, cache);
    EXPECT_EQ(gather.released, cached.released);
    EXPECT_EQ(gather.opening, cached.opening);
    EXPECT_EQ(gather.normal_stress_area, cached.normal_stress_area);
    // The cheap rejections' terms, each with the release's bits.
    EXPECT_EQ(physics::boundary_opening(m, u.data(), e), gather.opening) << "edge " << e;
    EXPECT_EQ(physics::boundary_tension(m, e, cache), gather.tension) << "edge " << e;
    EXPECT_EQ(physics::boundary_normal_stress_area(m, e, cache), gather.normal_stress_area) << "edge " << e;
    const double bound = physics::release_upper_bound(m, u.data(), e, cache, terms[e]);
    EXPECT_GE(bound, gather.released) << "edge " << e;
    EXPECT_NEAR(bound, energy_around(m, e, u.data()), 1e-6 * bound) << "edge " << e;
    tightest = std::min(tightest, (bound - gather.released) / bound);
    below += gather.released < 0.5 * bound ? 1 : 0;
    ++checked;
  }
  std::printf("%lld boundaries: smallest margin of the bound %.2e; %lld release less than half of it\n",
              static_cast<long long>(checked), tightest, static_cast<long long>(below));
  EXPECT_GT(checked, 500);
  EXPECT_GE(tightest, 0);
}

// opening_sign, from a boundary's two nodes, never contradicts the sign of the facet sum that the
// criterion tests (boundary_opening): on a smooth field, on boundaries opened 100 times, and under
// a simple shear, and with one boundary's jump tangential to it (its opening at rounding level,
// where only the sum can tell and opening_sign must answer 0).
TEST(Griffith, OpeningSignFromTheTwoNodesAgreesWithTheFacetSum) {
  model::Model m = testing::box_model({6 * kCell, 5 * kCell, 4 * kCell}, {6, 5, 4});
  const std::vector<physics::ReleaseBoundTerms> terms = physics::release_bound_terms(m);
  std::vector<double> opened = wavy_field(m);
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); e += 11)
    for (int i = 0; i < 3; ++i) opened[3 * m.edges[e][1] + i] *= 100;
  std::vector<double> shear(3 * m.nodes, 0.0);
  for (std::int64_t n = 0; n < m.nodes; ++n) shear[3 * n + 1] = 1e-3 * m.position[3 * n];
  std::int64_t decided = 0, undecided = 0;
  for (const std::vector<double>* u : {&opened, &shear}) {
    for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e) {
      const double sum = physics::boundary_opening(m, u->data(), e);
      const int sign = physics::opening_sign(m, u->data(), e, terms[e].facet_norm_sum);
      if (sign == 0) {
        ++undecided;
        continue;
      }
      ++decided;
      EXPECT_EQ(sign > 0, sum > 0) << "edge " << e << ": sum " << sum;
      EXPECT_EQ(sign < 0, sum < 0) << "edge " << e << ": sum " << sum;
    }
  }
  // Each boundary alone with a jump normal to its normal, so that its opening is rounding: the
  // two-node sign must leave it to the sum (or agree with it).
  std::vector<double> u(3 * m.nodes, 0.0);
  std::int64_t tangential = 0;
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e) {
    const auto& n = m.edge_normal[e];
    const double t[3] = {0.3e-9, -0.7e-9, 0.5e-9};
    const double tn = t[0] * n[0] + t[1] * n[1] + t[2] * n[2];
    for (int i = 0; i < 3; ++i) u[3 * m.edges[e][1] + i] = t[i] - tn * n[i];
    const double sum = physics::boundary_opening(m, u.data(), e);
    const int sign = physics::opening_sign(m, u.data(), e, terms[e].facet_norm_sum);
    tangential += sign == 0 ? 1 : 0;
    if (sign != 0) {
      EXPECT_EQ(sign > 0, sum > 0) << "tangential jump, edge " << e << ": sum " << sum;
    }
    for (int i = 0; i < 3; ++i) u[3 * m.edges[e][1] + i] = 0;
  }
  std::printf("%lld signs decided from the two nodes, %lld left to the sum; tangential jumps: %lld of %zu left\n",
              static_cast<long long>(decided), static_cast<long long>(undecided), static_cast<long long>(tangential),
              m.edges.size());
  EXPECT_GT(tangential, static_cast<std::int64_t>(m.edges.size()) / 2);
  EXPECT_GT(decided, static_cast<std::int64_t>(m.edges.size()));
  EXPECT_GT(undecided, 0);
}

// The step's shared pass (book_and_filter: four tets in vector lanes) books each tet with the bits
// of the one-tet path (want, compute_wanted) and of tet_stress, and flags it exactly as
// tensile_stress_may_reach does, on tets of intact and broken gradients, for thresholds on both
// sides of their largest stress.
TEST(Griffith, SharedStressPassGivesTheOneTetBitsAndFlags) {
  BrokenBox box = broken_box(13);
  const model::Model& m = box.model;
  const std::vector<double>& u = box.u;
  const std::int64_t tets = static_cast<std::int64_t>(m.tets.size());
  std::vector<std::int64_t> ids;
  for (std::int64_t t = 0; t < tets; t += 1 + t % 3) ids.push_back(t);
  ids.pop_back();  // 479 tets: not a multiple of 4, so the scalar tail runs too
  ASSERT_NE(ids.size() % 4, 0u);
  physics::TetStressCache one;
  one.begin_step(tets);
  for (std::int64_t t : ids) one.want(t);
  one.compute_wanted(m, u.data());
  std::vector<double> thresholds(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const double* s = one.at(ids[i]).s;
    // Around the tet's own stress scale, so that every test of the filter decides some of them.
    thresholds[i] = (0.2 + 0.1 * static_cast<double>(i % 11)) * std::sqrt(s[0] * s[0] + s[4] * s[4] + s[8] * s[8]);
  }
  physics::TetStressCache shared;
  shared.begin_step(tets);
  std::vector<std::uint8_t> flags(ids.size(), 2);
  shared.book_and_filter(m, u.data(), ids.data(), thresholds.data(), static_cast<std::int64_t>(ids.size()),
                         flags.data());
  std::int64_t flagged = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const std::int64_t t = ids[i];
    ASSERT_TRUE(shared.has(t));
    // Against tet_stress itself, all nine components.
    const physics::TetStress direct = physics::tet_stress(m, u.data(), t);
    for (int k = 0; k < 9; ++k) {
      EXPECT_EQ(shared.at(t).s[k], direct.s[k]) << "tet " << t << " component " << k;
      EXPECT_EQ(one.at(t).s[k], direct.s[k]) << "tet " << t << " component " << k;
    }
    EXPECT_EQ(shared.energy(t), one.energy(t)) << "tet " << t;
    EXPECT_EQ(shared.stress_norm(t), one.stress_norm(t)) << "tet " << t;
    EXPECT_EQ(flags[i], physics::tensile_stress_may_reach(one.at(t), thresholds[i]) ? 1 : 0) << "tet " << t;
    flagged += flags[i];
  }
  std::printf("%zu tets, %lld flagged\n", ids.size(), static_cast<long long>(flagged));
  EXPECT_GT(flagged, 0);
  EXPECT_LT(flagged, static_cast<std::int64_t>(ids.size()));
  EXPECT_FALSE(shared.has(2));  // tet 2 is not in the subset (0, 1, 3, 4, 6, ...)
}

// A nucleation candidate joins only from a tet whose own term may pass (tet_may_pass_strength):
// on every boundary of a box with broken and intact tets, at strengths at the boundary's own
// averaged normal stress as computed (and an ulp above and below it), whenever the strength test
// passes, some tet of the boundary says it may. And the per-tet test must decide something: at
// 1.05 times each boundary's largest per-tet share, every tet refuses.
TEST(Griffith, ATetRefusesABoundaryOnlyWhereTheStrengthTestFails) {
  BrokenBox box = broken_box(7);
  const model::Model& m = box.model;
  const std::int64_t tets = static_cast<std::int64_t>(m.tets.size());
  physics::TetStressCache cache;
  cache.begin_step(tets);
  for (std::int64_t t = 0; t < tets; ++t) cache.want(t);
  cache.compute_wanted(m, box.u.data());
  std::int64_t passing = 0, refused_above = 0, tensile = 0;
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); ++e) {
    const double sum = physics::boundary_normal_stress_area(m, e, cache);
    if (sum <= 0) continue;
    tensile += 1;
    const auto any_tet_may = [&](double strength) {
      bool any = false;
      for (std::int64_t k = m.edge_facet_begin[e]; k < m.edge_facet_begin[e + 1]; ++k) {
        const std::int64_t t = m.edge_facets[k] / 6;
        any = any ||
              physics::tet_may_pass_strength(m, t, static_cast<int>(m.edge_facets[k] % 6), e, cache.at(t), strength);
      }
      return any;
    };
    const double at = sum / m.edge_area[e];
    for (double strength : {std::nextafter(at, 0.0), at, std::nextafter(at, 2 * at), 0.5 * at}) {
      if (sum < strength * m.edge_area[e]) continue;  // the test refuses: nothing to prove
      passing += 1;
      EXPECT_TRUE(any_tet_may(strength)) << "edge " << e << " strength " << strength;
    }
    double largest_share = 0;
    for (std::int64_t k = m.edge_facet_begin[e]; k < m.edge_facet_begin[e + 1]; ++k) {
      const std::int64_t slot = m.edge_facets[k];
      const physics::TetStress st = cache.at(slot / 6);
      const auto& n = m.edge_normal[e];
      double nsn = 0;
      for (int i = 0; i < 3; ++i) nsn += n[i] * (st.s[3 * i] * n[0] + st.s[3 * i + 1] * n[1] + st.s[3 * i + 2] * n[2]);
      largest_share = std::max(largest_share, nsn);
    }
    refused_above += any_tet_may(1.05 * largest_share) ? 0 : 1;
  }
  std::printf("%lld tensile boundaries, %lld passing strengths, all kept; %lld refused by every tet above\n",
              static_cast<long long>(tensile), static_cast<long long>(passing), static_cast<long long>(refused_above));
  EXPECT_GT(passing, 2 * tensile);
  EXPECT_EQ(refused_above, tensile);
}

// Uniform draws in [-1, 1) from a 64-bit LCG, for the nucleation filter's random stresses.
struct Uniform {
  std::uint64_t state;
  double operator()() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1p-53 * 2 - 1;
  }
};

// sigma = Q diag(l) Q^T with a random rotation Q, as an exactly symmetric TetStress (and sigma).
physics::TetStress rotated_stress(const Eigen::Vector3d& l, Uniform& uniform, Eigen::Matrix3d& sigma) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(uniform(), uniform(), uniform(), uniform()).normalized();
  sigma = q.toRotationMatrix() * l.asDiagonal() * q.toRotationMatrix().transpose();
  physics::TetStress st;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) st.s[3 * i + j] = 0.5 * (sigma(i, j) + sigma(j, i));
  return st;
}

// The other side of the filter: it flags a tet only where the padded closed form reaches the
// threshold too, so its trigonometry-free proofs of "above" (a diagonal entry, Sylvester's minors at
// the threshold) flag nothing the closed form would skip. Random stresses as below, repeated
// eigenvalues included, and thresholds from half the stress below the largest eigenvalue to half
// above it; most of them are settled without the closed form.
TEST(Griffith, NucleationFilterFlagsOnlyWhatTheClosedFormFlags) {
  Uniform uniform{123456789};
  std::int64_t flagged = 0, checked = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Eigen::Vector3d l(uniform(), uniform(), uniform());
    if (trial % 3 == 1) l[1] = l[2];
    if (trial % 3 == 2) l[0] = l[1] = l[2];
    l *= 3e9;
    Eigen::Matrix3d sigma;
    const physics::TetStress st = rotated_stress(l, uniform, sigma);
    const double largest = l.maxCoeff(), scale = sigma.norm();
    const double bound = physics::largest_principal_bound(st);
    for (double offset : {-0.5, -0.1, -1e-3, -1e-6, -1e-9, 0.0, 1e-9, 1e-6, 1e-3, 0.1, 0.5}) {
      const double threshold = largest + offset * scale;
      const bool flag = physics::tensile_stress_may_reach(st, threshold);
      EXPECT_TRUE(!flag || bound >= threshold)
          << "trial " << trial << ": flagged at " << threshold << " where the closed form gives " << bound;
      flagged += flag;
      ++checked;
    }
  }
  std::printf("%lld of %lld thresholds flagged, none the closed form skips\n", static_cast<long long>(flagged),
              static_cast<long long>(checked));
  EXPECT_GT(flagged, checked / 3);
}

// The nucleation filter may skip a tet only where its largest principal stress is below the
// threshold: over random stresses, also with two or three equal largest eigenvalues (where the
// closed form is ill-conditioned) and thresholds within 1e-12 of the eigenvalue, it never
// answers false for a tet whose largest stress is at or above the threshold (Eigen's eigenvalue
// lowered by 1e-13 of the stress), and it answers false for nearly every tet whose largest stress
// lies 1e-6 of the stress below the threshold.
TEST(Griffith, NucleationFilterNeverSkipsATetAtItsThreshold) {
  Uniform uniform{987654321};
  std::int64_t checked = 0, tight = 0, below = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    // sigma = Q diag(l) Q^T with a random rotation and eigenvalues of a few GPa, some repeated.
    Eigen::Vector3d l(uniform(), uniform(), uniform());
    if (trial % 4 == 1) l[1] = l[2];
    if (trial % 4 == 2) l[0] = l[1] = l[2];
    if (trial % 4 == 3) {
      // The two largest within 1e-10 to 1e-7 of each other, where acos of the closed form is
      // ill-conditioned.
      std::sort(l.data(), l.data() + 3);
      l[1] = l[2] * (1 - std::pow(10.0, -7 - 3 * (0.5 + 0.5 * uniform())) * (l[2] > 0 ? 1 : -1));
    }
    l *= 3e9;
    Eigen::Matrix3d sigma;
    const physics::TetStress st = rotated_stress(l, uniform, sigma);
    Eigen::Matrix3d sym;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) sym(i, j) = st.s[3 * i + j];
    const double largest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(sym).eigenvalues()[2];
    const double scale = sym.norm();
    for (double offset : {-1e-12, -1e-13, 0.0}) {
      const double threshold = largest - 1e-13 * scale + offset * scale;  // at or just below lambda_max
      EXPECT_TRUE(physics::tensile_stress_may_reach(st, threshold))
          << "trial " << trial << ": lambda_max " << largest << " threshold " << threshold;
      ++checked;
    }
    tight += 1;
    below += physics::tensile_stress_may_reach(st, largest + 1e-6 * scale) ? 0 : 1;
  }
  std::printf("%lld thresholds at lambda_max all flagged; %lld of %lld tets skipped 1e-6 above it\n",
              static_cast<long long>(checked), static_cast<long long>(below), static_cast<long long>(tight));
  EXPECT_GT(below, 0.99 * static_cast<double>(tight));
}

// The stable dt is chosen once, from the intact mesh's element frequencies; breaks change the
// gradients of the tets around them. One Kuhn cell's six tets are congruent, so the largest
// element frequency of the cell is every tet's: over 300 random break patterns it never rises, so
// the set-up dt stays below the element bound after any of them (a numpy check over 300 random
// tets and all 63 patterns of each found the same, largest ratio 0.99997).
TEST(Griffith, BreaksNeverRaiseAnElementFrequency) {
  const model::Model intact = testing::box_model({kCell, kCell, kCell}, {1, 1, 1});
  const double omega0 = integrate::element_frequency(intact).omega_max;
  std::uint64_t state = 12345;
  double worst = 0;
  for (int pattern = 0; pattern < 300; ++pattern) {
    model::Model m = intact;
    std::vector<std::uint8_t> broken(m.edges.size(), 0);
    for (std::size_t e = 0; e < m.edges.size(); ++e) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      if ((state >> 33) % 3 == 0) break_edge(m, broken, static_cast<std::int32_t>(e));
    }
    worst = std::max(worst, integrate::element_frequency(m).omega_max / omega0);
  }
  std::printf("%zu tets, %zu edges: largest element frequency after 300 break patterns %.6f of the intact one\n",
              intact.tets.size(), intact.edges.size(), worst);
  EXPECT_EQ(intact.tets.size(), 6u);
  EXPECT_LE(worst, 1 + 1e-12);
}

TEST(Griffith, TranslationsGiveZeroStrainAfterBreaks) {
  model::Model m = testing::box_model({5 * kCell, 5 * kCell, 5 * kCell}, {5, 5, 5});
  std::vector<std::uint8_t> broken(m.edges.size(), 0);
  for (std::int32_t e = 0; e < static_cast<std::int32_t>(m.edges.size()); e += 3) break_edge(m, broken, e);
  std::vector<double> u(3 * m.nodes), f(3 * m.nodes);
  for (std::int64_t n = 0; n < m.nodes; ++n)
    u[3 * n] = 0.3 * kCell, u[3 * n + 1] = -0.2 * kCell, u[3 * n + 2] = 0.1 * kCell;
  double worst = 0;
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(m.tets.size()); ++t) {
    double eps[6];
    physics::tet_strain(m, t, u.data(), eps);
    for (double x : eps) worst = std::max(worst, std::abs(x));
  }
  EXPECT_LT(worst, 1e-14);  // strain of a 0.3-cell translation: round-off only
  physics::elastic_forces(m, u.data(), f.data());
  double fmax = 0;
  for (double x : f) fmax = std::max(fmax, std::abs(x));
  // Force scale of a unit strain on one cell: E h^2 = 7e-2 N.
  EXPECT_LT(fmax, 1e-12 * 7e-2);
  // The broken tets' gradients still sum to zero (node 0's is implied by it) and differ from
  // the intact ones, so the breaks did act.
  int changed = 0;
  model::Model intact = testing::box_model({5 * kCell, 5 * kCell, 5 * kCell}, {5, 5, 5});
  for (std::size_t t = 0; t < m.grad.size(); ++t)
    for (int i = 0; i < 9; ++i) changed += m.grad[t].g[i] != intact.grad[t].g[i];
  EXPECT_GT(changed, 1000);
}

// Runs `steps` leapfrog steps on the model with every dof free; calls `between` after each.
template <typename Between>
void run_free(model::Model& m, std::vector<double>& u, std::vector<double>& v, int steps, double& max_force,
              const Between& between) {
  const auto& scheme = integrate::scheme_table(Scheme::kLeapfrog);
  const double dt = 0.5 * scheme.stability_limit / integrate::element_frequency(m).omega_max;
  std::vector<double> f(3 * m.nodes);
  bool valid = false;
  max_force = 0;
  for (int s = 0; s < steps; ++s) {
    integrate::advance(scheme, dt, m, {u.data(), v.data(), f.data(), &valid},
                       [&] { physics::elastic_forces(m, u.data(), f.data()); });
    for (double x : f) max_force = std::max(max_force, std::abs(x));
    between(dt);
  }
}

TEST(Griffith, BoxCutAlongAPlaneSeparatesIntoTwoFreeBodies) {
  const std::array<double, 3> box = {6 * kCell, 6 * kCell, 4 * kCell};
  for (bool cut : {true, false}) {
    model::Model m = testing::box_model(box, {6, 6, 4});
    testing::set_rollers(m, {});
    std::vector<std::uint8_t> broken(m.edges.size(), 0);
    if (cut)
      for (std::int32_t e : edges_crossing(m, 0.5 * box[1] + 0.5 * kCell)) break_edge(m, broken, e);
    // The halves move apart and slide past each other: opposite velocities, 1 m/s.
    std::vector<double> u(3 * m.nodes, 0.0), v(3 * m.nodes, 0.0);
    for (std::int64_t n = 0; n < m.nodes; ++n) {
      const double side = m.position[3 * n + 1] > 0.5 * box[1] + 0.5 * kCell ? 1.0 : -1.0;
      v[3 * n] = side * 0.6, v[3 * n + 1] = side * 0.8;
    }
    const std::vector<double> v0 = v;
    double max_force = 0;
    run_free(m, u, v, 200, max_force, [](double) {});
    double dv = 0;
    for (std::size_t i = 0; i < v.size(); ++i) dv = std::max(dv, std::abs(v[i] - v0[i]));
    std::printf("%s: max |f| %.3e N, max |dv| %.3e m/s, top half moved %.3e m\n", cut ? "cut" : "intact", max_force, dv,
                u[3 * (m.nodes - 1) + 1]);
    if (cut) {
      EXPECT_LT(max_force, 1e-16);  // no force between the halves (1 m/s over the run moves them ~1e-9 m)
      EXPECT_LT(dv, 1e-12);
      EXPECT_GT(u[3 * (m.nodes - 1) + 1], 0);
    } else {
      EXPECT_GT(max_force, 1e-9);  // the intact box resists: the test can tell them apart
      EXPECT_GT(dv, 1e-3);
    }
  }
}

TEST(Griffith, CompressionNeverBreaksAndTensionDoes) {
  model::Model m = testing::box_model({6 * kCell, 6 * kCell, 6 * kCell}, {6, 6, 6});
  for (double sign : {-1.0, 1.0}) {
    std::vector<double> u(3 * m.nodes);
    // Hydrostatic strain of 1e-3, and a tiny G_c so that any boundary allowed to break does.
    for (std::int64_t n = 0; n < m.nodes; ++n)
      for (int i = 0; i < 3; ++i) u[3 * n + i] = sign * 1e-3 * m.position[3 * n + i];
    model::Model copy = m;
    physics::Fracture fracture(copy, energy_settings(1e-9, true, ContactModel::kPaper, 1.0));
    std::vector<std::uint8_t> broken(copy.edges.size(), 0);
    std::vector<std::int32_t> order;
    physics::BreakOutcome out = fracture.break_boundaries(u.data(), broken, 1, order);
    if (sign < 0) {
      EXPECT_EQ(out.breaks, 0) << "a boundary in compression broke";
    } else {
      EXPECT_GT(out.breaks, 0);
    }
  }
}

// Compression with shear: every principal stress is compressive (strain zz -3e-3, xx = yy +0.5e-3,
// xz 1e-3: principal stresses about -5, -21 and -241 MPa), yet boundaries normal to x open a little and the
// shear releases energy across them. The opening test lets them break; the normal-stress test, which
// asks whether the stress presses the boundary shut, does not. Both break a box in tension.
TEST(Griffith, NormalStressTestKeepsCompressedShearIntact) {
  model::Model m = testing::box_model({6 * kCell, 6 * kCell, 6 * kCell}, {6, 6, 6});
  const double strain[3][3] = {{0.5e-3, 0, 1e-3}, {0, 0.5e-3, 0}, {1e-3, 0, -3e-3}};
  for (bool tension : {false, true}) {
    std::vector<double> u(3 * m.nodes);
    for (std::int64_t n = 0; n < m.nodes; ++n)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          u[3 * n + i] += (tension ? (i == j ? 1e-3 : 0) : strain[i][j]) * m.position[3 * n + j];
    std::int64_t breaks[2];
    for (CompressionTest test : {CompressionTest::kOpening, CompressionTest::kNormalStress}) {
      model::Model copy = m;
      physics::FractureSettings settings = energy_settings(1e-9, true, ContactModel::kPaper, 1.0);
      settings.compression_test = test;
      physics::Fracture fracture(copy, settings);
      std::vector<std::uint8_t> broken(copy.edges.size(), 0);
      std::vector<std::int32_t> order;
      breaks[static_cast<int>(test)] = fracture.break_boundaries(u.data(), broken, 1, order).breaks;
    }
    std::printf("%s: %lld breaks with the opening test, %lld with the normal-stress test\n",
                tension ? "tension" : "compressed shear", static_cast<long long>(breaks[0]),
                static_cast<long long>(breaks[1]));
    EXPECT_GT(breaks[0], 0);
    if (tension) {
      EXPECT_EQ(breaks[1], breaks[0]);
    } else {
      EXPECT_EQ(breaks[1], 0) << "a boundary the stress presses shut broke";
    }
  }
}

// Same breaks in the same order for 1 and 2 threads, on a model big enough to run in parallel.
TEST(Griffith, BreakOrderIsTheSameForOneAndTwoThreads) {
  std::vector<std::vector<std::int32_t>> orders;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    model::Model m = testing::box_model({24 * kCell, 24 * kCell, 24 * kCell}, {24, 24, 24});
    std::vector<double> u = wavy_field(m);
    for (double& x : u) x *= 40;  // about 4% strain: many boundaries pass
    physics::Fracture fracture(m, energy_settings(7.8125, true, ContactModel::kPaper, 1.0));
    std::vector<std::uint8_t> broken(m.edges.size(), 0);
    std::vector<std::int32_t> order;
    physics::BreakOutcome first = fracture.break_boundaries(u.data(), broken, 1, order);
    physics::Fracture front_only(m, energy_settings(7.8125, false, ContactModel::kPaper, 1.0));
    front_only.restore(broken);
    const std::int64_t front = front_only.front_size();
    // At the same displacement no front boundary passes (the breaks relieved them); at 1.5 times
    // it the front-only step, a gather above the parallel cut-off, breaks more.
    for (double& x : u) x *= 1.5;
    physics::BreakOutcome second = front_only.break_boundaries(u.data(), broken, 2, order);
    std::printf("%d threads: %lld breaks in the full scan, %lld more from the front of %lld\n", threads,
                static_cast<long long>(first.breaks), static_cast<long long>(second.breaks),
                static_cast<long long>(front));
    EXPECT_GT(m.nodes, testing::kParallelNodes);
    EXPECT_GT(front, testing::kParallelCandidates);
    EXPECT_LE(5 * front, static_cast<std::int64_t>(m.tets.size()));  // the gather, not the sweep
    EXPECT_GT(first.breaks, 10);
    EXPECT_GT(second.breaks, 0);
    orders.push_back(order);
  }
  omp_set_num_threads(2);
  EXPECT_EQ(orders[0], orders[1]);
}

// fracture.front_reach "nodes" puts on the front every boundary of the tets around the broken
// boundary's two particles: a superset of "edge" (the tets around the boundary itself), about two
// cells wide.
TEST(Griffith, NodesFrontReachHoldsTheEdgeFrontAndMore) {
  model::Model m = testing::box_model({6 * kCell, 6 * kCell, 6 * kCell}, {6, 6, 6});
  std::vector<std::uint8_t> broken(m.edges.size(), 0);
  const std::int32_t e = static_cast<std::int32_t>(m.edges.size() / 2);
  broken[e] = 1;
  std::int64_t sizes[2];
  for (FrontReach reach : {FrontReach::kEdge, FrontReach::kNodes}) {
    model::Model copy = m;
    physics::FractureSettings s = energy_settings(7.8125, false, ContactModel::kFrictionless, 1.0);
    s.front_reach = reach;
    physics::Fracture fracture(copy, s);
    fracture.restore(broken);
    sizes[static_cast<int>(reach)] = fracture.front_size();
  }
  std::printf("front of one broken boundary: %lld (edge), %lld (nodes)\n", static_cast<long long>(sizes[0]),
              static_cast<long long>(sizes[1]));
  EXPECT_GT(sizes[0], 0);
  EXPECT_GT(sizes[1], 2 * sizes[0]);
}

TEST(CrackFaces, BrokenFacesDoNotPassThroughEachOtherUnderCompression) {
  const std::array<double, 3> box = {6 * kCell, 6 * kCell, 4 * kCell};
  const double y_cut = 0.5 * box[1] + 0.5 * kCell;
  for (bool collide : {true, false}) {
    model::Model m = testing::box_model(box, {6, 6, 4});
    testing::set_rollers(m, {});
    std::vector<std::uint8_t> broken(m.edges.size(), 0);
    for (std::int32_t e : edges_crossing(m, y_cut)) break_edge(m, broken, e);
    physics::Fracture fracture(m, energy_settings(7.8125, false, ContactModel::kPaper, 1.0));
    fracture.restore(broken);
    // The halves are driven into each other at 2 m/s relative speed.
    std::vector<double> u(3 * m.nodes, 0.0), v(3 * m.nodes, 0.0);
    for (std::int64_t n = 0; n < m.nodes; ++n) v[3 * n + 1] = m.position[3 * n + 1] > y_cut ? -1.0 : 1.0;
    double kinetic0 = 0;
    for (std::int64_t n = 0; n < m.nodes; ++n) kinetic0 += 0.5 * m.mass[n] * v[3 * n + 1] * v[3 * n + 1];
    double min_gap = 0, loss = 0, max_force = 0, step_dt = 0;
    std::int64_t collisions = 0;
    run_free(m, u, v, 400, max_force, [&](double dt) {
      step_dt = dt;
      if (collide) {
        physics::CollisionOutcome c = fracture.collide(u.data(), v.data());
        collisions += c.collisions;
        loss += c.energy_loss;
      }
      min_gap = std::min(min_gap, smallest_gap(m, y_cut, u));
    });
    double top_momentum = 0, top_mass = 0;
    for (std::int64_t n = 0; n < m.nodes; ++n)
      if (m.position[3 * n + 1] > y_cut) top_momentum += m.mass[n] * v[3 * n + 1], top_mass += m.mass[n];
    const double top_vy = top_momentum / top_mass;
    std::printf(
        "%s: min gap %.3e m (2 m/s x dt = %.3e m), %lld exchanges, loss %.2e J of %.2e J, top half's mean vy %.3f "
        "m/s\n",
        collide ? "collisions" : "no collisions", min_gap, 2 * step_dt, static_cast<long long>(collisions), loss,
        kinetic0, top_vy);
    if (collide) {
      // The gap can close by at most one step of approach before the exchange reverses it.
      EXPECT_GT(min_gap, -2.0 * 2 * step_dt);
      EXPECT_GT(top_vy, 0.5);                       // the top half bounced back up
      EXPECT_LT(std::abs(loss), 1e-12 * kinetic0);  // e_gls = 1: elastic
    } else {
      EXPECT_LT(min_gap, -100 * 2 * step_dt);  // without them the halves pass through
    }
  }
}

// fracture.closed_faces "carry": the two halves of a cut box driven into each other at 2 m/s.
// The closed faces push back with the normal stiffness the boundaries had intact: the halves do
// not pass through, bounce apart, and the energy (kinetic + strain + the faces' k_n g^2 / 2) is
// conserved as the scheme conserves it; no momentum is exchanged; the faces' forces are the
// gradient of their energy and sum to zero.
TEST(CrackFaces, ClosedFacesCarryCompressionConservatively) {
  const std::array<double, 3> box = {6 * kCell, 6 * kCell, 4 * kCell};
  const double y_cut = 0.5 * box[1] + 0.5 * kCell;
  model::Model m = testing::box_model(box, {6, 6, 4});
  testing::set_rollers(m, {});
  std::vector<std::uint8_t> broken(m.edges.size(), 0);
  for (std::int32_t e : edges_crossing(m, y_cut)) break_edge(m, broken, e);
  physics::FractureSettings settings = energy_settings(7.8125, false, ContactModel::kFrictionless, 1.0);
  settings.closed_faces = ClosedFaces::kCarry;
  physics::Fracture fracture(m, settings);
  fracture.restore(broken);
  const auto& scheme = integrate::scheme_table(Scheme::kLeapfrog);
  const double omega = integrate::element_frequency(m).omega_max;
  // The stiffest face spring alone, k_n (1/m_a + 1/m_b), against the elements' bound.
  double spring = 0;
  for (std::int32_t e : edges_crossing(m, y_cut))
    spring = std::max(spring,
                      std::sqrt(m.edge_normal_stiffness[e] * (1 / m.mass[m.edges[e][0]] + 1 / m.mass[m.edges[e][1]])));
  std::printf("stiffest face spring %.3g rad/s, element bound %.3g rad/s\n", spring, omega);
  EXPECT_LT(spring, omega);
  std::vector<double> drift;
  for (double fraction : {0.5, 0.25}) {
    std::vector<double> u(3 * m.nodes, 0.0), v(3 * m.nodes, 0.0), f(3 * m.nodes);
    for (std::int64_t n = 0; n < m.nodes; ++n) v[3 * n + 1] = m.position[3 * n + 1] > y_cut ? -1.0 : 1.0;
    const auto energy = [&] {
      double k = 0;
      for (std::int64_t n = 0; n < m.nodes; ++n)
        for (int i = 0; i < 3; ++i) k += 0.5 * m.mass[n] * v[3 * n + i] * v[3 * n + i];
      return k + physics::strain_energy(m, u.data()) + fracture.closure_energy(u.data());
    };
    const double e0 = energy(), dt = fraction * scheme.stability_limit / omega;
    const int steps = static_cast<int>(std::lround(200 / fraction));
    bool valid = false;
    double min_gap = 0, worst = 0;
    std::int64_t closed_steps = 0;
    for (int step = 0; step < steps; ++step) {
      std::int64_t closed = 0;
      integrate::advance(scheme, dt, m, {u.data(), v.data(), f.data(), &valid}, [&] {
        physics::elastic_forces(m, u.data(), f.data());
        closed = fracture.add_closure_forces(u.data(), f.data());
      });
      closed_steps += closed > 0 ? 1 : 0;
      EXPECT_EQ(fracture.collide(u.data(), v.data()).collisions, 0);
      worst = std::max(worst, std::abs(energy() - e0) / e0);
      min_gap = std::min(min_gap, smallest_gap(m, y_cut, u));
    }
    double top_momentum = 0, top_mass = 0;
    for (std::int64_t n = 0; n < m.nodes; ++n)
      if (m.position[3 * n + 1] > y_cut) top_momentum += m.mass[n] * v[3 * n + 1], top_mass += m.mass[n];
    std::printf(
        "carry, dt = %.2f of the limit: min gap %.3e m, closed on %lld of %d steps, largest energy error "
        "%.2e, top half's mean vy %.3f m/s\n",
        fraction, min_gap, static_cast<long long>(closed_steps), steps, worst, top_momentum / top_mass);
    EXPECT_GT(closed_steps, 10);
    EXPECT_GT(min_gap, -1e-3 * kCell);  // without the faces the halves pass by 0.03 cells in 400 steps
    EXPECT_GT(top_momentum / top_mass, 0.5);
    drift.push_back(worst);
  }
  // A bounded second-order error (the scheme's), not a growing one: halving dt quarters it.
  EXPECT_LT(drift[0], 5e-3);
  EXPECT_LT(drift[1], 0.3 * drift[0]);
  // The faces' forces: minus the gradient of their energy (central differences), summing to zero.
  std::vector<double> u(3 * m.nodes, 0.0), g(3 * m.nodes, 0.0), d(3 * m.nodes);
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i) d[i] = std::sin(1.7 * static_cast<double>(i) + 0.3);
  for (std::int64_t n = 0; n < m.nodes; ++n) u[3 * n + 1] = (m.position[3 * n + 1] > y_cut ? -1e-3 : 1e-3) * kCell;
  ASSERT_GT(fracture.add_closure_forces(u.data(), g.data()), 0);
  double fd = 0, sum[3] = {0, 0, 0}, scale = 0;
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i) fd += g[i] * d[i], sum[i % 3] += g[i], scale += std::abs(g[i]);
  const double h = 1e-6 * kCell;
  std::vector<double> up = u, down = u;
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i) up[i] += h * d[i], down[i] -= h * d[i];
  const double slope = (fracture.closure_energy(up.data()) - fracture.closure_energy(down.data())) / (2 * h);
  EXPECT_NEAR(fd, -slope, 1e-6 * std::abs(slope));
  for (double x : sum) EXPECT_LT(std::abs(x), 1e-12 * scale);
}

TEST(CrackFaces, ZeroRestitutionStopsTheApproachAndBooksTheLoss) {
  model::Model m = testing::box_model({2 * kCell, 2 * kCell, 2 * kCell}, {2, 2, 2});
  testing::set_rollers(m, {});
  std::vector<std::uint8_t> broken(m.edges.size(), 0);
  const std::int32_t e = static_cast<std::int32_t>(m.edges.size() / 2);
  break_edge(m, broken, e);
  physics::Fracture fracture(m, energy_settings(7.8125, false, ContactModel::kPaper, 0.0));
  fracture.restore(broken);
  std::vector<double> u(3 * m.nodes, 0.0), v(3 * m.nodes, 0.0);
  const auto n = physics::boundary_normal(m, e);
  const std::int64_t a = m.edges[e][0], b = m.edges[e][1];
  for (int i = 0; i < 3; ++i) v[3 * a + i] = 2 * n[i], v[3 * b + i] = -n[i];
  const double before = 0.5 * (m.mass[a] * 4 + m.mass[b] * 1);
  physics::CollisionOutcome c = fracture.collide(u.data(), v.data());
  ASSERT_EQ(c.collisions, 1);
  double rel = 0, momentum = 0;
  for (int i = 0; i < 3; ++i) rel += (v[3 * b + i] - v[3 * a + i]) * n[i];
  for (int i = 0; i < 3; ++i) momentum += (m.mass[a] * v[3 * a + i] + m.mass[b] * v[3 * b + i]) * n[i];
  EXPECT_NEAR(rel, 0, 1e-14);
  EXPECT_NEAR(momentum, 2 * m.mass[a] - m.mass[b], 1e-12 * (m.mass[a] + m.mass[b]));
  // Perfectly plastic: the loss is the relative kinetic energy 1/2 mu v_rel^2.
  const double mu = m.mass[a] * m.mass[b] / (m.mass[a] + m.mass[b]);
  EXPECT_NEAR(c.energy_loss, 0.5 * mu * 9, 1e-10 * before);
}

}  // namespace
}  // namespace pdsfem

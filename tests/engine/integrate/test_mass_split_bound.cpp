// The balanced mass-split bound that dt comes from (integrate/mass_split_bound.h): it bounds the
// assembled omega_max from above, it is much tighter than the rho V / 4 split, its split never
// gives a node more mass than it has, each tet's value is the eigenvalue an independent dense
// eigensolve of M_t^-1/2 K_t M_t^-1/2 gives (closure springs included), and breaks can raise a
// tet's value above the intact bound, which is why the engine checks every tet a break changes.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "integrate/mass_split_bound.h"
#include "integrate/stable_dt.h"
#include "model/model.h"
#include "pdsfem/mesh.h"
#include "physics/griffith.h"

namespace pdsfem {
namespace {

// The jittered 30 um cube of bench_stability at 2 um: the engine's own mesher, 3,925 nodes.
model::Model jittered_cube() {
  Scene s;
  s.plate.size = {30e-6, 30e-6, 30e-6};
  s.impactor.edge_distance = 15e-6;
  s.mesh.fine_spacing = 2e-6;
  s.mesh.coarse_spacing = 2e-6;
  s.mesh.fine_radius = 0;
  s.mesh.jitter = 0.15;
  s.mesh.seed = 1;
  Result<Mesh> mesh = build_mesh(s);
  EXPECT_TRUE(mesh.is_ok());
  return model::build_model(s, *mesh);
}

// Every fourth edge broken, by a fixed pattern.
std::vector<std::uint8_t> broken_pattern(const model::Model& m, int one_in) {
  std::vector<std::uint8_t> broken(m.edges.size(), 0);
  std::uint64_t state = 2024;
  for (auto& b : broken) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    b = (state >> 33) % one_in == 0;
  }
  return broken;
}

TEST(MassSplitBound, BoundsTheAssembledFrequencyFromAboveAndIsTighterThanTheVolumeSplit) {
  const model::Model m = jittered_cube();
  const auto bound = integrate::MassSplitBound::balanced(m);
  const double uniform = integrate::element_frequency(m).omega_max;
  // Power iteration converges from below: a bound under it would be no bound.
  const double assembled = integrate::assembled_frequency(m, 3000);
  std::printf("omega: balanced split %.4e, rho V / 4 split %.4e, assembled %.4e (balanced / assembled %.3f)\n",
              bound.omega_max(), uniform, assembled, bound.omega_max() / assembled);
  EXPECT_GE(bound.omega_max(), assembled);
  EXPECT_LT(bound.omega_max(), 0.7 * uniform);    // measured 0.595
  EXPECT_LT(bound.omega_max(), 1.4 * assembled);  // measured 1.325
  // The split: per node at most its mass, and all but the float rounding of it.
  std::vector<double> sum(m.nodes, 0.0);
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (int a = 0; a < 4; ++a) sum[m.tets[t][a]] += bound.share(static_cast<std::int64_t>(t), a);
  double lowest = 1;
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    EXPECT_LE(sum[n], m.mass[n]) << "node " << n;
    lowest = std::min(lowest, sum[n] / m.mass[n]);
  }
  EXPECT_GT(lowest, 1 - 1e-6);
}

// K_t (12 x 12) of a tet: V B^T D B, plus k_t n n^T on the jump of each broken edge (its spring).
Eigen::Matrix<double, 12, 12> element_stiffness(const model::Model& m, std::int64_t t,
                                                const std::vector<std::uint8_t>* broken) {
  const auto& tg = m.grad[t];
  double g[4][3];
  for (int a = 1; a < 4; ++a)
    for (int i = 0; i < 3; ++i) g[a][i] = tg.g[3 * (a - 1) + i];
  for (int i = 0; i < 3; ++i) g[0][i] = -(g[1][i] + g[2][i] + g[3][i]);
  const double lam = m.material.lambda, mu = m.material.mu;
  // K_ab = V [lambda g_a g_b^T + mu (g_b g_a^T + (g_a.g_b) I)], written out rather than via Voigt.
  Eigen::Matrix<double, 12, 12> k = Eigen::Matrix<double, 12, 12>::Zero();
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) {
      const double dot = g[a][0] * g[b][0] + g[a][1] * g[b][1] + g[a][2] * g[b][2];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          k(3 * a + i, 3 * b + j) = tg.volume * (lam * g[a][i] * g[b][j] + mu * (g[b][i] * g[a][j] + (i == j) * dot));
    }
  if (!broken) return k;
  for (int e = 0; e < 6; ++e) {
    const std::int32_t edge = m.tet_edge[6 * t + e];
    if (!(*broken)[edge]) continue;
    const Eigen::Vector3d n(m.edge_normal[edge][0], m.edge_normal[edge][1], m.edge_normal[edge][2]);
    const Eigen::Vector3d s(m.facet_vector[6 * t + e][0], m.facet_vector[6 * t + e][1], m.facet_vector[6 * t + e][2]);
    const double ns = n.dot(s);
    const double kt = (lam * ns * ns + mu * (s.squaredNorm() + ns * ns)) / tg.volume;
    Eigen::Matrix<double, 12, 1> d = Eigen::Matrix<double, 12, 1>::Zero();
    d.segment<3>(3 * model::kTetEdges[e][1]) = n;
    d.segment<3>(3 * model::kTetEdges[e][0]) = -n;
    k += kt * d * d.transpose();
  }
  return k;
}

double dense_eigenvalue(const model::Model& m, const integrate::MassSplitBound& bound, std::int64_t t,
                        const std::vector<std::uint8_t>* broken) {
  Eigen::Matrix<double, 12, 1> inv_sqrt_w;
  for (int a = 0; a < 4; ++a)
    for (int i = 0; i < 3; ++i) inv_sqrt_w(3 * a + i) = 1 / std::sqrt(bound.share(t, a));
  const Eigen::Matrix<double, 12, 12> a =
      inv_sqrt_w.asDiagonal() * element_stiffness(m, t, broken) * inv_sqrt_w.asDiagonal();
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>>(a).eigenvalues()(11);
}

// The balancing rounds after the first take each tet's largest eigenvalue by Laguerre's method from
// an upper bound. Over random positive semi-definite 6 x 6 matrices, a third of them with their two
// or three largest eigenvalues equal (as a symmetric tet's are) and some of rank 3, started from 1
// to 10 times above it, it agrees with the eigensolver to 1e-13 of the largest eigenvalue and never
// falls below it by more than that.
TEST(MassSplitBound, LaguerresLargestEigenvalueAgreesWithTheEigensolverFromAnyBoundAbove) {
  std::srand(7);
  auto uniform = [] { return static_cast<double>(std::rand()) / RAND_MAX; };
  double worst = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Eigen::Matrix<double, 6, 6> q = Eigen::Matrix<double, 6, 6>::Random().householderQr().householderQ();
    Eigen::Matrix<double, 6, 1> e;
    for (int i = 0; i < 6; ++i) e(i) = uniform();
    if (trial % 3 == 1) e(1) = e(0);                                                  // a double largest eigenvalue...
    if (trial % 3 == 2) e(1) = e(2) = e(0) = 1;                                       // ...or a triple one
    if (trial % 5 == 0) e(3) = e(4) = e(5) = 0;                                       // rank 3
    const Eigen::Matrix<double, 6, 6> g = 1e21 * q * e.asDiagonal() * q.transpose();  // the scale of G
    const double exact = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(g).eigenvalues()(5);
    std::array<double, 36> a;
    Eigen::Map<Eigen::Matrix<double, 6, 6>>(a.data()) = 0.5 * (g + g.transpose());
    for (double start : {1.0 + 1e-9, 1.3, 3.0, 10.0}) {
      const double got = integrate::top_eigenvalue_from_above(a, start * exact);
      worst = std::max(worst, std::abs(got - exact) / exact);
      EXPECT_NEAR(got / exact, 1, 1e-13) << "trial " << trial << " start " << start;
    }
  }
  std::printf("largest relative difference from the eigensolver: %.2e\n", worst);
  // A start below the largest eigenvalue, and the zero matrix, fall back to the eigensolver.
  std::array<double, 36> diag{};
  for (int i = 0; i < 6; ++i) diag[7 * i] = 1.0 + i;
  EXPECT_DOUBLE_EQ(integrate::top_eigenvalue_from_above(diag, 3.0), 6.0);
  EXPECT_EQ(integrate::top_eigenvalue_from_above(std::array<double, 36>{}, 0.0), 0.0);
}

TEST(MassSplitBound, EachTetsValueIsItsElementEigenvalueSpringsIncluded) {
  model::Model m = jittered_cube();
  const auto bound = integrate::MassSplitBound::balanced(m);
  const std::vector<std::uint8_t> broken = broken_pattern(m, 3);
  physics::apply_broken_set(m, broken);
  double worst = 0;
  int with_springs = 0;
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(m.tets.size()); t += 7) {
    for (const std::vector<std::uint8_t>* springs : {static_cast<const std::vector<std::uint8_t>*>(nullptr), &broken}) {
      const double ours = bound.tet_eigenvalue(m, t, springs);
      const double dense = dense_eigenvalue(m, bound, t, springs);
      worst = std::max(worst, std::abs(ours - dense) / dense);
      EXPECT_GE(ours, dense * (1 - 1e-9)) << "tet " << t;
      EXPECT_GE(bound.tet_eigenvalue(m, t, springs, true), ours * (1 - 1e-12)) << "the trace bounds it, tet " << t;
    }
    const double plain = bound.tet_eigenvalue(m, t, nullptr), sprung = bound.tet_eigenvalue(m, t, &broken);
    EXPECT_GE(sprung, plain * (1 - 1e-12)) << "springs only add stiffness, tet " << t;
    with_springs += sprung > plain * (1 + 1e-6);
  }
  std::printf("largest relative difference from the dense eigensolve %.2e; %d tets stiffer with springs\n", worst,
              with_springs);
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(with_springs, 100);
}

// Why the engine checks each tet a break changes: with the split fixed, breaks raise some tets'
// values (the rho V / 4 split never rises, Griffith.BreaksNeverRaiseAnElementFrequency; the
// balanced one does), so a tet near the bound could pass it; the rises stay far inside the margin
// that the default safety 0.9 leaves (1 / 0.81 in lambda).
TEST(MassSplitBound, BreaksCanRaiseATetsValueWithinTheDefaultMargin) {
  model::Model m = jittered_cube();
  const auto bound = integrate::MassSplitBound::balanced(m);
  const double intact = bound.omega_max() * bound.omega_max();
  std::vector<double> before(m.tets.size());
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(m.tets.size()); ++t)
    before[t] = bound.tet_eigenvalue(m, t, nullptr);
  double largest_rise = 0;
  for (int one_in : {10, 3, 2}) {
    model::Model b = m;
    const std::vector<std::uint8_t> broken = broken_pattern(b, one_in);
    physics::apply_broken_set(b, broken);
    double worst = 0, rise = 0;
    for (std::int64_t t = 0; t < static_cast<std::int64_t>(b.tets.size()); ++t) {
      const double l = bound.tet_eigenvalue(b, t, &broken);
      worst = std::max(worst, l);
      rise = std::max(rise, l / before[t]);
    }
    std::printf(
        "1 in %d edges broken, closure springs on: largest tet value %.4f of the intact bound, largest rise "
        "of one tet %.4f (omega)\n",
        one_in, std::sqrt(worst / intact), std::sqrt(rise));
    EXPECT_LT(worst, intact / (0.9 * 0.9)) << "1 in " << one_in;
    largest_rise = std::max(largest_rise, rise);
  }
  EXPECT_GT(largest_rise, 1.01);
}

// Two congruent tets apart, at dyadic coordinates so that their gradients, masses and values are
// equal bit for bit, and a third, twice their size (so lower in frequency).
model::Model twin_tets() {
  const double u = std::ldexp(1.0, -20);  // about 0.95 um
  Mesh mesh;
  mesh.x = {0, u, 0, 0, 4 * u, 5 * u, 4 * u, 4 * u, 8 * u, 10 * u, 8 * u, 8 * u};
  mesh.y = {0, 0, u, 0, 0, 0, u, 0, 0, 0, 2 * u, 0};
  mesh.z = {0, 0, 0, u, 0, 0, 0, u, 0, 0, 0, 2 * u};
  mesh.tets = {{0, 1, 2, 3}, {4, 5, 6, 7}, {8, 9, 10, 11}};
  mesh.box = {10 * u, 2 * u, 2 * u};
  Scene s;
  s.plate.size = mesh.box;
  return model::build_model(s, mesh);
}

// The bound's evaluation and the broken tets' largest value skip most eigensolves (a trace, then a
// Cholesky certificate); they must give the value and the tet that eigensolving every tet gives,
// bit for bit: the largest value, and of the tets that reach it the first in the order of
// decreasing trace, then of increasing id. A certificate that passed too easily would pick a
// smaller value. The twin tets tie at the largest value and are listed as {1, 0, 2}: a tie-break by
// position in the list instead of by id, or a >= in the search, picks tet 1. The jittered case's
// list of tets is shuffled so that its positions are not its ids either.
TEST(MassSplitBound, TheLargestValueIsWhatEigensolvingEveryTetGivesBitForBit) {
  const model::Model jittered = jittered_cube(), twins = twin_tets();
  const auto jittered_bound = integrate::MassSplitBound::balanced(jittered);
  const auto twins_bound = integrate::MassSplitBound::balanced(twins);
  const std::vector<std::uint8_t> broken = broken_pattern(jittered, 3);
  model::Model b = jittered;
  physics::apply_broken_set(b, broken);
  std::vector<std::int64_t> some;
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(b.tets.size()); t += 3) some.push_back(t);
  std::uint64_t state = 7;
  for (std::size_t i = some.size() - 1; i > 0; --i) {  // Fisher-Yates with a fixed generator
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    std::swap(some[i], some[(state >> 33) % (i + 1)]);
  }
  const std::vector<std::int64_t> twins_listed = {1, 0, 2};
  struct Case {
    const char* name;
    const model::Model* model;
    const integrate::MassSplitBound* bound;  // balanced on the intact model
    const std::vector<std::int64_t>* tets;
    const std::vector<std::uint8_t>* springs;
  };
  for (const Case c : {Case{"jittered, every tet", &jittered, &jittered_bound, nullptr, nullptr},
                       Case{"jittered, broken, a shuffled third", &b, &jittered_bound, &some, &broken},
                       Case{"jittered, broken, every tet", &b, &jittered_bound, nullptr, &broken},
                       Case{"twin tets, listed 1, 0, 2", &twins, &twins_bound, &twins_listed, nullptr}}) {
    const integrate::MassSplitBound& bound = *c.bound;
    const std::int64_t n =
        c.tets ? static_cast<std::int64_t>(c.tets->size()) : static_cast<std::int64_t>(c.model->tets.size());
    auto tet_at = [&](std::int64_t i) { return c.tets ? (*c.tets)[i] : i; };
    // Brute force: every tet eigensolved, the first in (trace down, id up) order that reaches the max.
    double best = 0, best_trace = 0;
    std::int64_t best_tet = -1;
    int certified = 0, at_best = 0;
    for (std::int64_t i = 0; i < n; ++i) {
      const std::int64_t t = tet_at(i);
      const double exact = bound.tet_eigenvalue(*c.model, t, c.springs);
      const double trace = bound.tet_eigenvalue(*c.model, t, c.springs, true);
      EXPECT_LE(exact, trace) << "the search assumes the trace bounds the value, tet " << t;
      if (exact > best || (exact == best && (trace > best_trace || (trace == best_trace && t < best_tet))))
        best = exact, best_trace = trace, best_tet = t;
      // The certificate: never below the value, and passing just above it.
      EXPECT_FALSE(bound.tet_eigenvalue_below(*c.model, t, c.springs, exact)) << "tet " << t;
      certified += bound.tet_eigenvalue_below(*c.model, t, c.springs, exact * (1 + 1e-8));
    }
    for (std::int64_t i = 0; i < n; ++i) at_best += bound.tet_eigenvalue(*c.model, tet_at(i), c.springs) == best;
    std::printf("%s: %lld tets, %d at the largest value, tet %lld first\n", c.name, static_cast<long long>(n), at_best,
                static_cast<long long>(best_tet));
    const auto largest = bound.largest(*c.model, c.tets, c.springs);
    EXPECT_EQ(largest.lambda, best) << c.name;
    EXPECT_EQ(largest.tet, best_tet) << c.name;
    EXPECT_EQ(certified, n) << c.name << ": the certificate proves a value 1e-8 above the eigenvalue";
    if (c.model == &twins) {
      EXPECT_EQ(at_best, 2) << "the twins tie";
      EXPECT_EQ(best_tet, 0);
    }
    if (!c.springs) {
      integrate::MassSplitBound copy = bound;
      EXPECT_EQ(copy.evaluated(*c.model), std::sqrt(best)) << c.name;
      EXPECT_EQ(copy.tet(), best_tet) << c.name;
      EXPECT_EQ(bound.omega_max(), std::sqrt(best)) << c.name << ": balanced ends on the same evaluation";
    }
  }
}

}  // namespace
}  // namespace pdsfem

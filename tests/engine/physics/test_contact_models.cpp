// The contact models never reverse the tangential relative velocity except the study's, which
// reverses it by design: the impulse alone on many random contacts, and a sphere striking a box
// obliquely (every particle it touches). The penalty law pushes every particle inside the sphere by
// its depth, along the normal, and books its potential.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/box_model.h"
#include "physics/momentum_exchange.h"
#include "physics/sphere_contact.h"

namespace pdsfem {
namespace {

struct Split {
  double normal;
  std::array<double, 3> tangential;
};

Split split(const double rel[3], const double n[3]) {
  const double rn = rel[0] * n[0] + rel[1] * n[1] + rel[2] * n[2];
  return {rn, {rel[0] - rn * n[0], rel[1] - rn * n[1], rel[2] - rn * n[2]}};
}

double dot(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

TEST(ContactImpulse, FrictionlessAndCoulombNeverReverseSlidingAndThePaperModelDoes) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> uni(0.1, 2.0);
  int coulomb_stopped = 0, coulomb_slowed = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    double n[3] = {g(rng), g(rng), g(rng)};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& x : n) x /= len;
    double rel[3] = {g(rng), g(rng), g(rng)};
    const Split before = split(rel, n);
    if (before.normal >= 0) continue;  // only approaching pairs are exchanged
    const double w_all = uni(rng), w[3] = {w_all, w_all, w_all};
    for (ContactModel kind : {ContactModel::kFrictionless, ContactModel::kCoulomb, ContactModel::kPaper}) {
      const double e = 1.0, mu = 0.3;
      double J[3], after_rel[3];
      physics::contact_impulse(kind, e, mu, rel, n, w, J);
      for (int i = 0; i < 3; ++i) after_rel[i] = rel[i] + w[i] * J[i];
      const Split after = split(after_rel, n);
      EXPECT_NEAR(after.normal, -e * before.normal, 1e-12 * std::abs(before.normal));
      const double t0 = dot(before.tangential, before.tangential), t01 = dot(before.tangential, after.tangential);
      if (kind == ContactModel::kPaper) {
        EXPECT_NEAR(t01, -t0, 1e-9 * t0);  // reversed: a tangential restitution of +1
      } else {
        EXPECT_GE(t01, -1e-12 * t0) << contact_model_name(kind) << " reversed the sliding";
        EXPECT_LE(dot(after.tangential, after.tangential), t0 * (1 + 1e-12));
      }
      if (kind == ContactModel::kFrictionless) {
        EXPECT_NEAR(t01, t0, 1e-9 * t0);
      }
      if (kind == ContactModel::kCoulomb) {
        // The tangential impulse is at most mu times the normal one.
        double jn = 0, jt2 = 0;
        for (int i = 0; i < 3; ++i) jn += J[i] * n[i];
        for (int i = 0; i < 3; ++i) jt2 += (J[i] - jn * n[i]) * (J[i] - jn * n[i]);
        EXPECT_LE(std::sqrt(jt2), mu * std::abs(jn) * (1 + 1e-12));
        (dot(after.tangential, after.tangential) < 1e-20 * t0 ? coulomb_stopped : coulomb_slowed) += 1;
      }
    }
  }
  std::printf("coulomb: %d contacts stopped sliding, %d slowed\n", coulomb_stopped, coulomb_slowed);
  EXPECT_GT(coulomb_stopped, 0);
  EXPECT_GT(coulomb_slowed, 0);
}

// A 25 um sphere moving at (60, -100, 40) m/s overlapping the top face of a box: one contact
// call, and every particle it exchanged with keeps the sign of its tangential relative velocity
// under frictionless and Coulomb contact (or stops sliding); the study's model flips it. The
// sphere is made heavy (1 ug) so that its velocity is the same for every exchange of the call.
TEST(SphereContact, ObliqueHitKeepsTheSignOfTheTangentialRelativeVelocity) {
  model::Model m = testing::box_model({20e-6, 10e-6, 20e-6}, {10, 5, 10});
  testing::set_rollers(m, {});
  for (ContactModel kind : {ContactModel::kFrictionless, ContactModel::kCoulomb, ContactModel::kPaper}) {
    physics::SphereContact contact(m, kind, 1.0, 0.5);
    physics::Sphere sphere{12.5e-6, 1e-9, {10e-6, 10e-6 + 12.5e-6 - 1.5e-6, 10e-6}, {60, -100, 40}};
    std::vector<double> u(3 * m.nodes, 0.0), v(3 * m.nodes, 0.0);
    const physics::Sphere s0 = sphere;
    physics::ContactOutcome out = contact.apply(u.data(), v.data(), sphere, 1e-12);
    ASSERT_GT(out.contacts, 3);
    int kept = 0, reversed = 0, stopped = 0;
    for (std::int64_t a = 0; a < m.nodes; ++a) {
      if (v[3 * a] == 0 && v[3 * a + 1] == 0 && v[3 * a + 2] == 0) continue;
      double n[3], d2 = 0;
      for (int i = 0; i < 3; ++i) n[i] = m.position[3 * a + i] - s0.position[i], d2 += n[i] * n[i];
      for (double& x : n) x /= std::sqrt(d2);
      // Relative velocity before (the particle at rest, the sphere at its initial velocity; the
      // sphere's change over one call is below 1e-3 of it) and after this particle's exchange.
      const double rel0[3] = {-s0.velocity[0], -s0.velocity[1], -s0.velocity[2]};
      const double rel1[3] = {v[3 * a] - sphere.velocity[0], v[3 * a + 1] - sphere.velocity[1],
                              v[3 * a + 2] - sphere.velocity[2]};
      const auto t0 = split(rel0, n).tangential, t1 = split(rel1, n).tangential;
      if (dot(t1, t1) < 1e-6 * dot(t0, t0)) {  // below the sphere's own change over the call
        ++stopped;
      } else {
        (dot(t0, t1) > 0 ? kept : reversed) += 1;
      }
    }
    std::printf("%s: %d exchanges, tangential sign kept %d, stopped %d, reversed %d\n", contact_model_name(kind),
                out.contacts, kept, stopped, reversed);
    if (kind == ContactModel::kPaper) {
      EXPECT_EQ(kept, 0);
    } else {
      EXPECT_EQ(reversed, 0);
    }
  }
}

// Every particle inside the sphere gets dt r depth along its outward normal, whether it approaches
// or not, except on a fixed component; none outside does; the sphere takes the whole reaction,
// fixed components included (its support holds the particle); the potential and the pushed mass
// are those of the particles inside.
TEST(SphereContact, PenaltyPushesEveryParticleInsideByItsDepthAlongTheNormal) {
  model::Model m = testing::box_model({20e-6, 10e-6, 20e-6}, {10, 5, 10});
  testing::set_rollers(m, {1});  // the top face fixed in y: its particles take no y push
  const double rate = 3e20, dt = 2e-11;
  physics::SphereContact contact(m, ContactModel::kFrictionless, 1.0, 0.0, {rate, dt});
  physics::Sphere sphere{12.5e-6, 1e-9, {10e-6, 10e-6 + 12.5e-6 - 1.5e-6, 10e-6}, {0, -100, 0}};
  std::vector<double> u(3 * m.nodes, 0.0), v(3 * m.nodes, 0.0);
  for (std::int64_t a = 0; a < m.nodes; ++a) v[3 * a + 1] = -200;  // receding from the sphere: no exchange would act
  const std::vector<double> v0 = v;
  const physics::Sphere s0 = sphere;
  physics::ContactOutcome out = contact.apply(u.data(), v.data(), sphere, dt);
  ASSERT_GT(out.contacts, 3);
  double reaction[3] = {0, 0, 0}, stored = 0, mass = 0;
  int inside = 0, fixed = 0;
  for (std::int64_t a = 0; a < m.nodes; ++a) {
    double n[3], d2 = 0;
    for (int i = 0; i < 3; ++i) n[i] = m.position[3 * a + i] - s0.position[i], d2 += n[i] * n[i];
    const double len = std::sqrt(d2), depth = s0.radius - len;
    for (double& x : n) x /= len;
    for (int i = 0; i < 3; ++i) {
      const double push = depth > 0 ? dt * rate * depth * n[i] : 0.0;
      const bool free = m.inverse_mass_dof[3 * a + i] != 0;
      EXPECT_NEAR(v[3 * a + i] - v0[3 * a + i], free ? push : 0.0, 1e-9 * std::abs(dt * rate * s0.radius))
          << "node " << a;
      reaction[i] -= m.mass[a] * push;
      if (depth > 0 && !free) ++fixed;
    }
    if (depth > 0) stored += 0.5 * m.mass[a] * rate * depth * depth, mass += m.mass[a], ++inside;
  }
  EXPECT_GT(fixed, 0);
  EXPECT_EQ(out.contacts, inside);
  EXPECT_NEAR(out.stored_energy, stored, 1e-12 * stored);
  EXPECT_NEAR(contact.potential(u.data(), s0), stored, 1e-12 * stored);
  EXPECT_NEAR(out.inside_mass, mass, 1e-12 * mass);
  EXPECT_EQ(out.energy_loss, 0.0);
  const double scale = s0.mass * std::abs(sphere.velocity[1] - s0.velocity[1]);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(s0.mass * (sphere.velocity[i] - s0.velocity[i]), reaction[i], 1e-9 * scale) << "component " << i;
}

}  // namespace
}  // namespace pdsfem

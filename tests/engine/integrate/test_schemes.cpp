// The time schemes: their order of accuracy measured on the elastic model, energy conservation,
// and the largest stable dt measured by bisection against the limit predicted from the
// coefficients and the assembled omega_max.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/box_model.h"
#include "integrate/scheme.h"
#include "integrate/stable_dt.h"
#include "integrate/stepper.h"
#include "physics/elastic_force.h"

namespace pdsfem {
namespace {

struct Trajectory {
  std::vector<double> u, v;
  double max_energy_drift = 0;  // relative
};

double total_energy(const model::Model& m, const std::vector<double>& u, const std::vector<double>& v) {
  double k = 0;
  for (std::int64_t n = 0; n < m.nodes; ++n)
    for (int i = 0; i < 3; ++i) k += 0.5 * m.mass[n] * v[3 * n + i] * v[3 * n + i];
  return k + physics::strain_energy(m, u.data());
}

// Integrates from a smooth initial displacement over `duration` with `steps` steps.
Trajectory integrate(const model::Model& m, Scheme scheme, double duration, int steps, const std::vector<double>& u0) {
  Trajectory t{u0, std::vector<double>(u0.size(), 0.0)};
  std::vector<double> f(u0.size());
  bool valid = false;
  const double e0 = total_energy(m, t.u, t.v);
  const double dt = duration / steps;
  for (int s = 0; s < steps; ++s) {
    integrate::advance(integrate::scheme_table(scheme), dt, m, {t.u.data(), t.v.data(), f.data(), &valid},
                       [&] { physics::elastic_forces(m, t.u.data(), f.data()); });
    t.max_energy_drift = std::max(t.max_energy_drift, std::abs(total_energy(m, t.u, t.v) - e0) / e0);
  }
  return t;
}

model::Model small_model() {
  model::Model m = testing::box_model({4e-6, 3e-6, 3e-6}, {4, 3, 3});
  return m;
}

std::vector<double> smooth_displacement(const model::Model& m) {
  std::vector<double> u(3 * m.nodes);
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    const double* p = &m.position[3 * n];
    double s = std::sin(M_PI * p[0] / m.box[0]) * std::sin(0.5 * M_PI * p[1] / m.box[1]);
    u[3 * n] = 1e-9 * s * p[2] / m.box[2];
    u[3 * n + 1] = 2e-9 * s;
    u[3 * n + 2] = 1e-9 * s * (1 - p[2] / m.box[2]);
    for (int i = 0; i < 3; ++i) u[3 * n + i] *= m.inverse_mass_dof[3 * n + i] > 0;
  }
  return u;
}

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0, s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i])), s = std::max(s, std::abs(b[i]));
  return d / s;
}

class SchemeOrder : public ::testing::TestWithParam<Scheme> {};

TEST_P(SchemeOrder, TrajectoryErrorShrinksAtTheSchemesOrder) {
  const model::Model m = small_model();
  const auto& table = integrate::scheme_table(GetParam());
  const double omega = integrate::element_frequency(m).omega_max;
  // Ten periods of the highest element mode; the coarsest dt is a third of the stability limit.
  const double duration = 10 * 2 * M_PI / omega;
  const int base_steps = static_cast<int>(std::ceil(duration * omega / (table.stability_limit / 3)));
  const std::vector<double> u0 = smooth_displacement(m);
  const Trajectory reference = integrate(m, Scheme::kPefrl, duration, base_steps * 32, u0);
  double previous = 0;
  std::vector<double> rates;
  for (int refine : {1, 2, 4}) {
    Trajectory t = integrate(m, GetParam(), duration, base_steps * refine, u0);
    double err = distance(t.u, reference.u);
    if (refine > 1) rates.push_back(std::log2(previous / err));
    previous = err;
  }
  for (double rate : rates) EXPECT_NEAR(rate, table.order, 0.35) << table.name;
  std::printf("%s: convergence rates %.3f %.3f\n", table.name, rates[0], rates[1]);
}

TEST_P(SchemeOrder, EnergyStaysBoundedWithoutContactOrFracture) {
  const model::Model m = small_model();
  const auto& table = integrate::scheme_table(GetParam());
  const double omega = integrate::element_frequency(m).omega_max;
  const double dt = 0.5 * table.stability_limit / omega;
  Trajectory t = integrate(m, GetParam(), 2000 * dt, 2000, smooth_displacement(m));
  // Symplectic schemes keep the energy error bounded (no drift): a few percent at half the limit.
  EXPECT_LT(t.max_energy_drift, table.order == 2 ? 0.05 : 0.02) << table.name;
}

INSTANTIATE_TEST_SUITE_P(AllSchemes, SchemeOrder,
                         ::testing::Values(Scheme::kLeapfrog, Scheme::kForestRuth, Scheme::kPefrl, Scheme::kBilateral),
                         [](const auto& info) { return std::string(scheme_name(info.param)); });

TEST(SchemeTables, StabilityLimitsMatchTheLiterature) {
  EXPECT_NEAR(integrate::scheme_table(Scheme::kLeapfrog).stability_limit, 2.0, 1e-9);
  EXPECT_NEAR(integrate::scheme_table(Scheme::kForestRuth).stability_limit, 1.5734, 1e-3);
  EXPECT_NEAR(integrate::scheme_table(Scheme::kPefrl).stability_limit, 2.9894, 1e-3);
  EXPECT_EQ(integrate::scheme_table(Scheme::kLeapfrog).force_evaluations, 1);
  EXPECT_EQ(integrate::scheme_table(Scheme::kForestRuth).force_evaluations, 3);
  EXPECT_EQ(integrate::scheme_table(Scheme::kPefrl).force_evaluations, 4);
}

// Runs a random initial state for many steps and says whether the energy blew up.
bool blows_up(const model::Model& m, Scheme scheme, double dt, int steps) {
  std::vector<double> u(3 * m.nodes), v(3 * m.nodes, 0.0), f(3 * m.nodes);
  std::uint64_t x = 12345;
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    u[i] = 1e-9 * (static_cast<double>(x >> 11) / 9007199254740992.0 - 0.5) * (m.inverse_mass_dof[i] > 0);
  }
  bool valid = false;
  const double e0 = total_energy(m, u, v);
  for (int s = 0; s < steps; ++s)
    integrate::advance(integrate::scheme_table(scheme), dt, m, {u.data(), v.data(), f.data(), &valid},
                       [&] { physics::elastic_forces(m, u.data(), f.data()); });
  return !(total_energy(m, u, v) < 100 * e0);
}

class SchemeStability : public ::testing::TestWithParam<Scheme> {};

TEST_P(SchemeStability, MeasuredLargestStableDtMatchesThePrediction) {
  const model::Model m = small_model();
  const auto& table = integrate::scheme_table(GetParam());
  const double omega = integrate::assembled_frequency(m, 3000);
  const double predicted = table.stability_limit / omega;
  double lo = 0.8 * predicted, hi = 1.2 * predicted;
  ASSERT_FALSE(blows_up(m, GetParam(), lo, 3000));
  ASSERT_TRUE(blows_up(m, GetParam(), hi, 3000));
  for (int i = 0; i < 8; ++i) {
    double mid = 0.5 * (lo + hi);
    (blows_up(m, GetParam(), mid, 2000) ? hi : lo) = mid;
  }
  std::printf("%s: largest stable dt measured/predicted = %.4f\n", table.name, lo / predicted);
  // Eight halvings of [0.8, 1.2] resolve 0.16% of the prediction; the prediction's omega is a
  // power-iteration estimate from below, so the measured limit may sit a step under it (0.9984
  // for the fourth-order schemes). 0.3% is two bisection steps.
  EXPECT_NEAR(lo / predicted, 1.0, 0.003) << table.name << ": measured " << lo << " s, predicted " << predicted << " s";
  // The element bound used to choose dt is conservative: omega_element >= omega_assembled.
  EXPECT_GE(integrate::element_frequency(m).omega_max, omega * (1 - 1e-6));
}

INSTANTIATE_TEST_SUITE_P(AllSchemes, SchemeStability,
                         ::testing::Values(Scheme::kLeapfrog, Scheme::kForestRuth, Scheme::kPefrl, Scheme::kBilateral),
                         [](const auto& info) { return std::string(scheme_name(info.param)); });

}  // namespace
}  // namespace pdsfem

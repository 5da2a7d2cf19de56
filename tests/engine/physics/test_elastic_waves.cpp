// Elastic waves on the particle model: plane P and S pulses travel at c_L and c_S, and the force
// sweep gives the same bits on 1 and 2 threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "engine/box_model.h"
#include "integrate/scheme.h"
#include "integrate/stable_dt.h"
#include "integrate/stepper.h"
#include "physics/elastic_force.h"

namespace pdsfem {
namespace {

constexpr double kCell = 0.5e-6;
constexpr double kPulseWidthCells = 8;
// The README's bound. An 8-cell pulse on this lattice travels 0.18% (P) and 0.19% (S) slower
// than the continuum speed (dispersion); the run is deterministic, so the margin is real.
constexpr double kSpeedTolerance = 0.002;

// Centroid along x of the squared `component` displacement over nodes with x > x_min.
double centroid(const model::Model& m, const std::vector<double>& u, int component, double x_min) {
  double w = 0, wx = 0;
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    double x = m.position[3 * n];
    if (x <= x_min) continue;
    double a = u[3 * n + component] * u[3 * n + component];
    w += a, wx += a * x;
  }
  return wx / w;
}

// Launches a Gaussian pulse of `component` displacement at mid-length and measures the speed of
// its right-going half between two times.
double pulse_speed(model::Model& m, int component, double nominal_speed) {
  const double x0 = 0.5 * m.box[0], width = kPulseWidthCells * kCell;
  std::vector<double> u(3 * m.nodes, 0.0), v(3 * m.nodes, 0.0), f(3 * m.nodes);
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    double s = (m.position[3 * n] - x0) / width;
    u[3 * n + component] = 1e-9 * std::exp(-s * s);
  }
  const auto& scheme = integrate::scheme_table(Scheme::kLeapfrog);
  const double dt = 0.5 * scheme.stability_limit / integrate::element_frequency(m).omega_max;
  bool valid = false;
  auto run_until = [&](double t_end, double& t) {
    while (t < t_end) {
      integrate::advance(scheme, dt, m, {u.data(), v.data(), f.data(), &valid},
                         [&] { physics::elastic_forces(m, u.data(), f.data()); });
      t += dt;
    }
  };
  double t = 0;
  // Separated halves after 3 widths of travel; stop well before the right end reflects them.
  const double t1 = 3 * width / nominal_speed, t2 = t1 + (0.5 * m.box[0] - 7 * width) / nominal_speed;
  run_until(t1, t);
  double c1 = centroid(m, u, component, x0), time1 = t;
  run_until(t2, t);
  double c2 = centroid(m, u, component, x0), time2 = t;
  return (c2 - c1) / (time2 - time1);
}

TEST(ElasticWaves, PlanePWaveTravelsAtTheLongitudinalSpeed) {
  model::Model m = testing::box_model({240 * kCell, 4 * kCell, 4 * kCell}, {240, 4, 4});
  testing::set_rollers(m, {1, 2});  // plane strain across the pulse: no lateral motion
  const double c_l = m.material.p_wave_speed();
  EXPECT_NEAR(c_l, 5780, 0.005 * 5780);
  double c = pulse_speed(m, 0, c_l);
  std::printf("P pulse: %.1f m/s (c_L %.1f m/s)\n", c, c_l);
  EXPECT_NEAR(c / c_l, 1.0, kSpeedTolerance) << "measured " << c << " m/s";
}

TEST(ElasticWaves, PlaneSWaveTravelsAtTheShearSpeed) {
  model::Model m = testing::box_model({240 * kCell, 4 * kCell, 4 * kCell}, {240, 4, 4});
  // A shear wave polarised in y needs shear tractions on the y faces; holding u_x and u_z at
  // zero everywhere supplies them and leaves u_y(x, t) = g(x - c_S t) exact in the continuum.
  testing::set_rollers(m, {});
  for (std::int64_t n = 0; n < m.nodes; ++n) m.inverse_mass_dof[3 * n] = m.inverse_mass_dof[3 * n + 2] = 0;
  const double c_s = m.material.s_wave_speed();
  EXPECT_NEAR(c_s, 3423, 0.005 * 3423);
  double c = pulse_speed(m, 1, c_s);
  std::printf("S pulse: %.1f m/s (c_S %.1f m/s)\n", c, c_s);
  EXPECT_NEAR(c / c_s, 1.0, kSpeedTolerance) << "measured " << c << " m/s";
}

// The lane widths this CPU can run: 4 always, 8 where it has AVX-512. The widest is what runs use;
// both must give the scalar sweep's bits.
std::vector<int> lane_widths() {
  std::vector<int> widths = {4};
  if (physics::set_force_sweep_lanes(8)) widths.push_back(8);
  physics::set_force_sweep_lanes(0);
  return widths;
}

TEST(ElasticForces, SameBitsOnOneAndTwoThreadsAndAsTheScalarSweepForEveryLaneWidth) {
  model::Model m = testing::box_model({40e-6, 20e-6, 20e-6}, {40, 20, 20});
  ASSERT_GT(m.nodes, 10000);
  std::vector<double> u(3 * m.nodes), reference(3 * m.nodes);
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i) u[i] = 1e-9 * std::sin(0.37 * static_cast<double>(i));
  physics::elastic_forces_scalar(m, u.data(), reference.data());
  const int saved = omp_get_max_threads();
  for (int lanes : lane_widths()) {
    ASSERT_TRUE(physics::set_force_sweep_lanes(lanes));
    ASSERT_EQ(physics::force_sweep_lanes(), lanes);
    for (int threads : {1, 2}) {
      omp_set_num_threads(threads);
      std::vector<double> f(3 * m.nodes);
      physics::elastic_forces(m, u.data(), f.data());
      EXPECT_EQ(std::memcmp(f.data(), reference.data(), f.size() * sizeof(double)), 0)
          << lanes << " lanes, " << threads << " threads";
    }
  }
  for (int lanes : lane_widths()) std::printf("force sweep checked with %d tets a lane group\n", lanes);
  physics::set_force_sweep_lanes(0);
  omp_set_num_threads(saved);
}

// The energies the sweep writes beside its forces (for the energy samples) are tet_strain_energy's
// bits in the vector lanes and the scalar tail, on one and two threads, for every lane width, and
// their sum is strain_energy's; asking for them leaves the forces' bits alone.
TEST(ElasticForces, EnergiesFromTheSweepAreTheStrainEnergyBits) {
  model::Model m = testing::box_model({40e-6, 20e-6, 20e-6}, {40, 20, 20});
  const std::int64_t tets = static_cast<std::int64_t>(m.tets.size());
  std::int64_t tails = 0;  // blocks whose last tets take the scalar path
  for (const auto& begins : m.schedule.level_block_begin)
    for (std::size_t b = 0; b + 1 < begins.size(); ++b) tails += (begins[b + 1] - begins[b]) % 4 != 0 ? 1 : 0;
  ASSERT_GT(tails, 0);
  std::vector<double> u(3 * m.nodes), f(3 * m.nodes), plain(3 * m.nodes);
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i) u[i] = 1e-9 * std::sin(0.37 * static_cast<double>(i));
  physics::elastic_forces(m, u.data(), plain.data());
  const int saved = omp_get_max_threads();
  for (int lanes : lane_widths()) {
    ASSERT_TRUE(physics::set_force_sweep_lanes(lanes));
    for (int threads : {1, 2}) {
      omp_set_num_threads(threads);
      std::vector<double> energy(tets, -1.0);
      physics::elastic_forces(m, u.data(), f.data(), energy.data());
      EXPECT_EQ(std::memcmp(f.data(), plain.data(), f.size() * sizeof(double)), 0)
          << lanes << " lanes, " << threads << " threads";
      std::int64_t differ = 0;
      for (std::int64_t t = 0; t < tets; ++t) differ += energy[t] == physics::tet_strain_energy(m, t, u.data()) ? 0 : 1;
      EXPECT_EQ(differ, 0) << lanes << " lanes, " << threads << " threads";
      EXPECT_EQ(physics::strain_energy_of(m, energy.data()), physics::strain_energy(m, u.data()));
      EXPECT_GT(physics::strain_energy(m, u.data()), 0);
    }
  }
  physics::set_force_sweep_lanes(0);
  omp_set_num_threads(saved);
}

}  // namespace
}  // namespace pdsfem

// Stability where the time schemes fail (issue 7), on small CGAL meshes of the engine's own mesher:
//  1. per scheme: the largest stable dt measured by bisection against the predicted limits
//     (stability_limit / omega_max, with omega_max from the assembled M^-1 K by power iteration,
//     from the balanced mass-split bound that the engine uses since 0.5, and from the rho V / 4
//     element bound that it used before), and the energy growth just above the measured
//     limit (dt = 1.01, 1.05, 1.2 times it);
//  2. mesh quality: the point-set jitter (0 .. 0.3) against the min radius ratio, the engine's bound,
//     the assembled omega_max and the measured stable dt of leapfrog;
//  3. slivers: one interior node pushed toward the opposite face of one of its tets (the mesher's
//     sliver repair undone by hand), against the default dt of the unperturbed mesh: which radius
//     ratio breaks the default dt, and does the engine's bound see it.
// Free vibration of the plate with its supports from a seeded random displacement; "stable" means
// the total energy stays below 1e4 times its initial value for `steps` steps (an unstable mode grows
// by orders of magnitude within a few hundred steps even 1e-4 above the limit).
//
//   tests/bench/bench_stability OUTDIR [--steps N]
// writes OUTDIR/stability_schemes.csv, stability_growth.csv, stability_jitter.csv, stability_sliver.csv.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "graded_scene.h"
#include "integrate/mass_split_bound.h"
#include "integrate/scheme.h"
#include "integrate/stable_dt.h"
#include "integrate/stepper.h"
#include "machine.h"
#include "model/model.h"
#include "pdsfem/mesh.h"
#include "physics/elastic_force.h"

namespace {

using Clock = std::chrono::steady_clock;
using pdsfem::Scheme;
namespace integ = pdsfem::integrate;

int g_steps = 3000;
constexpr double kBlowUp = 1e4;
constexpr int kPowerIterations = 4000;

struct Energy {
  double kinetic, strain;
  double total() const { return kinetic + strain; }
};

Energy energy(const pdsfem::model::Model& m, const std::vector<double>& u, const std::vector<double>& v) {
  double k = 0;
  for (std::int64_t n = 0; n < m.nodes; ++n)
    for (int i = 0; i < 3; ++i) k += 0.5 * m.mass[n] * v[3 * n + i] * v[3 * n + i];
  return {k, pdsfem::physics::strain_energy(m, u.data())};
}

void initial_state(const pdsfem::model::Model& m, std::vector<double>& u, std::vector<double>& v) {
  u.assign(3 * m.nodes, 0.0);
  v.assign(3 * m.nodes, 0.0);
  std::uint64_t state = 0x2545F4914F6CDD1Dull;
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    double r = static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
    u[i] = m.inverse_mass_dof[i] > 0 ? 1e-9 * r : 0.0;
  }
}

// Runs `steps` steps at dt; returns the largest E/E0 seen (stops early past kBlowUp unless `trace`).
// With `trace`, appends (step, E/E0) every `every` steps.
double run(const pdsfem::model::Model& m, const integ::SchemeTable& table, double dt, int steps,
           std::vector<std::pair<int, double>>* trace = nullptr, int every = 10, double stop_at = kBlowUp) {
  std::vector<double> u, v, f(3 * m.nodes);
  initial_state(m, u, v);
  bool valid = false;
  const double e0 = energy(m, u, v).total();
  double worst = 1;
  if (trace) trace->push_back({0, 1.0});
  for (int s = 1; s <= steps; ++s) {
    integ::advance(table, dt, m, {u.data(), v.data(), f.data(), &valid},
                   [&] { pdsfem::physics::elastic_forces(m, u.data(), f.data()); });
    const bool sample = trace ? (s % every == 0) : (s % 25 == 0 || s == steps);
    if (!sample) continue;
    double ratio = energy(m, u, v).total() / e0;
    if (!std::isfinite(ratio)) ratio = 1e300;
    worst = std::max(worst, ratio);
    if (trace) trace->push_back({s, ratio});
    if (ratio > stop_at) break;
  }
  return worst;
}

// Largest stable dt by bisection in [lo, hi] (lo stable, hi unstable) to a relative 2e-4.
double bisect_stable_dt(const pdsfem::model::Model& m, const integ::SchemeTable& table, double lo, double hi) {
  while (run(m, table, lo, g_steps) > kBlowUp) lo *= 0.8;
  while (run(m, table, hi, g_steps) <= kBlowUp) hi *= 1.25;
  while (hi - lo > 2e-4 * lo) {
    double mid = 0.5 * (lo + hi);
    (run(m, table, mid, g_steps) > kBlowUp ? hi : lo) = mid;
  }
  return lo;
}

struct Built {
  pdsfem::Mesh mesh;
  pdsfem::MeshStats stats;
  pdsfem::model::Model model;
};

bool build(const pdsfem::Scene& scene, Built& out, std::string* error) {
  auto mesh = pdsfem::build_mesh(scene, &out.stats);
  if (!mesh) {
    *error = mesh.status().to_string();
    return false;
  }
  out.mesh = *mesh;
  out.model = pdsfem::model::build_model(scene, out.mesh);
  return true;
}

const Scheme kSchemes[] = {Scheme::kLeapfrog, Scheme::kForestRuth, Scheme::kPefrl, Scheme::kBilateral};

void schemes_study(const std::string& dir) {
  pdsfem::Scene scene = pdsfem::bench::jittered_cube_scene(0.15, 1);
  Built b;
  std::string err;
  if (!build(scene, b, &err)) {
    std::fprintf(stderr, "mesh failed: %s\n", err.c_str());
    std::exit(1);
  }
  const auto& m = b.model;
  const double w_uniform = integ::element_frequency(m).omega_max;
  const double w_engine = integ::MassSplitBound::balanced(m).omega_max();
  const double w_asm = integ::assembled_frequency(m, kPowerIterations);
  const double w_asm_half = integ::assembled_frequency(m, kPowerIterations / 2);
  std::printf(
      "mesh: %lld nodes, %zu tets, min radius ratio %.3f, omega engine (balanced split) %.4e, rho V / 4 split %.4e, "
      "assembled %.4e (%.4e at %d it)\n",
      static_cast<long long>(m.nodes), m.tets.size(), b.stats.quality.min_radius_ratio, w_engine, w_uniform, w_asm,
      w_asm_half, kPowerIterations / 2);
  std::ofstream csv(dir + "/stability_schemes.csv");
  csv << "scheme,order,force_evaluations,stability_limit,nodes,tets,min_radius_ratio,omega_element,omega_assembled,"
         "omega_assembled_half_iterations,element_over_assembled,dt_engine_limit,dt_predicted_assembled,dt_measured,"
         "measured_over_predicted,measured_over_engine_limit,measured_per_force_evaluation,bisection_seconds,"
         "omega_uniform_split,engine_default_over_measured\n";
  std::ofstream growth(dir + "/stability_growth.csv");
  growth << "scheme,factor,dt,step,time_s,energy_ratio\n";
  for (Scheme sc : kSchemes) {
    const auto& t = integ::scheme_table(sc);
    const double predicted = t.stability_limit / w_asm;
    const double engine = t.stability_limit / w_engine;
    auto t0 = Clock::now();
    const double measured = bisect_stable_dt(m, t, 0.93 * predicted, 1.05 * predicted);
    const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf(
        "%-12s limit %.4f  dt engine %.4e  predicted %.4e  measured %.4e  measured/predicted %.4f  measured/engine "
        "%.4f (%.1f s)\n",
        t.name, t.stability_limit, engine, predicted, measured, measured / predicted, measured / engine, secs);
    char line[1024];
    std::snprintf(line, sizeof line,
                  "%s,%d,%d,%.8g,%lld,%zu,%.6g,%.8e,%.8e,%.8e,%.6f,%.8e,%.8e,%.8e,%.6f,%.6f,%.8e,%.2f,%.8e,%.6f\n",
                  t.name, t.order, t.force_evaluations, t.stability_limit, static_cast<long long>(m.nodes),
                  m.tets.size(), b.stats.quality.min_radius_ratio, w_engine, w_asm, w_asm_half, w_engine / w_asm,
                  engine, predicted, measured, measured / predicted, measured / engine, measured / t.force_evaluations,
                  secs, w_uniform, 0.9 * engine / measured);
    csv << line << std::flush;
    for (double factor : {0.99, 1.01, 1.05, 1.2}) {
      std::vector<std::pair<int, double>> trace;
      const double dt = factor * measured;
      run(m, t, dt, 1500, &trace, 5, 1e30);
      for (auto [step, ratio] : trace)
        growth << t.name << ',' << factor << ',' << dt << ',' << step << ',' << step * dt << ',' << ratio << '\n';
    }
  }
}

void jitter_study(const std::string& dir) {
  std::ofstream csv(dir + "/stability_jitter.csv");
  csv << "jitter,seed,nodes,tets,min_radius_ratio,mean_radius_ratio,min_dihedral_deg,slivers,max_frequency_factor,"
         "dt_ratio,repaired_nodes,omega_element,omega_assembled,element_over_assembled,dt_engine_default,"
         "dt_measured_leapfrog,default_over_measured,lattice_default_over_measured,error\n";
  const auto& lf = integ::scheme_table(Scheme::kLeapfrog);
  double lattice_default = 0;
  for (double jitter : {0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3}) {
    for (std::uint64_t seed : {1ull, 2ull}) {
      if (jitter == 0.0 && seed == 2) continue;
      Built b;
      std::string err;
      if (!build(pdsfem::bench::jittered_cube_scene(jitter, seed), b, &err)) {
        csv << jitter << ',' << seed << ",,,,,,,,,,,,,,,,,\"" << err << "\"\n";
        continue;
      }
      const auto& m = b.model;
      const auto& q = b.stats.quality;
      const double w_engine = integ::MassSplitBound::balanced(m).omega_max();
      const double w_asm = integ::assembled_frequency(m, kPowerIterations);
      const double dt_default = 0.9 * lf.stability_limit / w_engine;
      if (jitter == 0.0) lattice_default = dt_default;
      const double measured =
          bisect_stable_dt(m, lf, 0.93 * lf.stability_limit / w_asm, 1.05 * lf.stability_limit / w_asm);
      std::printf(
          "jitter %.2f seed %llu: %lld nodes, min rr %.3f, freq factor %.2f, repaired %lld, omega engine/asm %.3f, "
          "default/measured %.3f, lattice default/measured %.3f\n",
          jitter, static_cast<unsigned long long>(seed), static_cast<long long>(m.nodes), q.min_radius_ratio,
          q.max_frequency_factor, static_cast<long long>(b.stats.repaired_nodes), w_engine / w_asm,
          dt_default / measured, lattice_default / measured);
      char line[1024];
      std::snprintf(line, sizeof line,
                    "%.3f,%llu,%lld,%zu,%.6f,%.6f,%.4f,%lld,%.5f,%.5f,%lld,%.8e,%.8e,%.6f,%.8e,%.8e,%.6f,%.6f,\n",
                    jitter, static_cast<unsigned long long>(seed), static_cast<long long>(m.nodes), m.tets.size(),
                    q.min_radius_ratio, q.mean_radius_ratio, q.min_dihedral_deg, static_cast<long long>(q.slivers),
                    q.max_frequency_factor, q.dt_ratio, static_cast<long long>(b.stats.repaired_nodes), w_engine, w_asm,
                    w_engine / w_asm, dt_default, measured, dt_default / measured, lattice_default / measured);
      csv << line << std::flush;
    }
  }
}

double tet_volume(const pdsfem::Mesh& mesh, const std::array<std::int32_t, 4>& t) {
  double a[3][3];
  for (int k = 1; k < 4; ++k) {
    a[k - 1][0] = mesh.x[t[k]] - mesh.x[t[0]];
    a[k - 1][1] = mesh.y[t[k]] - mesh.y[t[0]];
    a[k - 1][2] = mesh.z[t[k]] - mesh.z[t[0]];
  }
  return (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
          a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])) /
         6.0;
}

void sliver_study(const std::string& dir) {
  pdsfem::Scene scene = pdsfem::bench::jittered_cube_scene(0.15, 1);
  Built b;
  std::string err;
  if (!build(scene, b, &err)) return;
  const auto& lf = integ::scheme_table(Scheme::kLeapfrog);
  const double dt_default = 0.9 * lf.stability_limit / integ::MassSplitBound::balanced(b.model).omega_max();
  // The interior node nearest the centre, and the first tet that holds it.
  std::int32_t node = 0;
  double best = 1e300;
  for (std::int64_t n = 0; n < b.mesh.node_count(); ++n) {
    double d = std::pow(b.mesh.x[n] - 15e-6, 2) + std::pow(b.mesh.y[n] - 15e-6, 2) + std::pow(b.mesh.z[n] - 15e-6, 2);
    if (d < best) best = d, node = static_cast<std::int32_t>(n);
  }
  std::array<std::int32_t, 4> tet{};
  for (const auto& t : b.mesh.tets)
    if (t[0] == node || t[1] == node || t[2] == node || t[3] == node) {
      tet = t;
      break;
    }
  // Foot of the node on the plane of the opposite face.
  std::array<std::int32_t, 3> face{};
  int k = 0;
  for (int i = 0; i < 4; ++i)
    if (tet[i] != node) face[k++] = tet[i];
  auto P = [&](std::int32_t n) { return std::array<double, 3>{b.mesh.x[n], b.mesh.y[n], b.mesh.z[n]}; };
  auto p0 = P(face[0]), p1 = P(face[1]), p2 = P(face[2]), p = P(node);
  std::array<double, 3> e1{p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]},
      e2{p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
  std::array<double, 3> nrm{e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                            e1[0] * e2[1] - e1[1] * e2[0]};
  double len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
  for (auto& c : nrm) c /= len;
  const double h = (p[0] - p0[0]) * nrm[0] + (p[1] - p0[1]) * nrm[1] + (p[2] - p0[2]) * nrm[2];
  std::ofstream csv(dir + "/stability_sliver.csv");
  csv << "flatten,min_radius_ratio,min_dihedral_deg,max_frequency_factor,omega_element,omega_assembled,"
         "dt_engine_default_unperturbed,dt_engine_limit,dt_measured_leapfrog,default_dt_energy_ratio,default_dt_stable,"
         "engine_refuses_mesh\n";
  for (double flatten : {0.0, 0.5, 0.7, 0.8, 0.9, 0.95, 0.97, 0.98, 0.99, 0.995}) {
    pdsfem::Mesh mesh = b.mesh;
    mesh.x[node] = p[0] - flatten * h * nrm[0];
    mesh.y[node] = p[1] - flatten * h * nrm[1];
    mesh.z[node] = p[2] - flatten * h * nrm[2];
    bool inverted = false;
    for (const auto& t : mesh.tets) inverted |= tet_volume(mesh, t) <= 0;
    if (inverted) {
      std::printf("flatten %.3f: a tet inverts, stop\n", flatten);
      break;
    }
    const auto q = pdsfem::measure_quality(mesh);
    auto m = pdsfem::model::build_model(scene, mesh);
    const double w_engine = integ::MassSplitBound::balanced(m).omega_max();
    const double w_asm = integ::assembled_frequency(m, kPowerIterations);
    const double measured =
        bisect_stable_dt(m, lf, 0.93 * lf.stability_limit / w_asm, 1.05 * lf.stability_limit / w_asm);
    const double ratio = run(m, lf, dt_default, g_steps);
    const bool refused = q.max_frequency_factor > pdsfem::kMaxFrequencyFactor;
    std::printf(
        "flatten %.3f: min rr %.4f, freq factor %.2f, omega engine %.3e asm %.3e, measured dt %.3e, default %.3e -> "
        "E/E0 "
        "%.3g%s\n",
        flatten, q.min_radius_ratio, q.max_frequency_factor, w_engine, w_asm, measured, dt_default, ratio,
        refused ? " (build_mesh would refuse)" : "");
    char line[1024];
    std::snprintf(line, sizeof line, "%.4f,%.6f,%.4f,%.5f,%.8e,%.8e,%.8e,%.8e,%.8e,%.6g,%d,%d\n", flatten,
                  q.min_radius_ratio, q.min_dihedral_deg, q.max_frequency_factor, w_engine, w_asm, dt_default,
                  lf.stability_limit / w_engine, measured, ratio, ratio <= kBlowUp ? 1 : 0, refused ? 1 : 0);
    csv << line << std::flush;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUTDIR [--steps N] [--only schemes|jitter|sliver]\n", argv[0]);
    return 2;
  }
  std::string dir = argv[1], only;
  for (int i = 2; i + 1 < argc; i += 2) {
    std::string a = argv[i];
    if (a == "--steps") g_steps = std::atoi(argv[i + 1]);
    if (a == "--only") only = argv[i + 1];
  }
  omp_set_num_threads(1);
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::printf("machine: %s, %u cores; %d steps per stability trial, blow-up at E/E0 > %.0e\n",
              pdsfem::bench::cpu_model().c_str(), pdsfem::bench::cores(), g_steps, kBlowUp);
  auto t0 = Clock::now();
  if (only.empty() || only == "schemes") schemes_study(dir);
  if (only.empty() || only == "jitter") jitter_study(dir);
  if (only.empty() || only == "sliver") sliver_study(dir);
  std::printf("total %.1f s\n", std::chrono::duration<double>(Clock::now() - t0).count());
  return 0;
}

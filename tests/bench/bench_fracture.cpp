// What cracking costs: the study's Table 2 cell phi 25 um, d = 1 um, 300 m/s on the table2-reduced
// mesh (0.75 um within 20 um of the impact point, graded to 8 um; tools/fracture_study/make_scene.py),
// stepped through the cracking window (the first break until --until, default 30 ns, about the
// contact time), once with fracture and once with fracture off over the same steps. Prints each
// stage's share of the cracking run and both runs' node-steps/s (issue 12's targets: fracture at
// most 20% of the step, the cracking run at least 0.5x the elastic one).
//   build/bin/bench_fracture [--fine SPACING_M] [--until SECONDS] [--threads T] [--velocity V]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "pdsfem/simulation.h"

namespace {

struct Window {
  long long first_step = 0, steps = 0, broken_before = 0, broken_after = 0;
  double wall = 0;
  nlohmann::json before, after;
};

pdsfem::Scene table2_cell(double fine, double velocity) {
  pdsfem::Scene s;
  s.name = "bench_fracture";
  s.impactor.diameter = 25e-6;
  s.impactor.velocity = velocity;
  s.impactor.edge_distance = 1e-6;
  s.plate.size = {150e-6, 150e-6, 60e-6};
  s.mesh.fine_spacing = fine;
  s.mesh.coarse_spacing = 8e-6;
  s.mesh.fine_radius = 20e-6;
  s.mesh.grading = 0.3;
  s.time.end_time = 1e-6;
  s.output.pictures = false;
  return s;
}

// Steps `sim` to `start` (the cracking run's first break when start < 0), then times up to `until`.
Window time_window(pdsfem::Simulation& sim, long long start, double until) {
  Window w;
  if (start < 0) {
    while (sim.result()["broken_facets"].get<long long>() == 0 && sim.time() < until) sim.step();
  } else {
    while (sim.steps() < start) sim.step();
  }
  w.first_step = sim.steps();
  w.before = sim.result();
  const auto t0 = std::chrono::steady_clock::now();
  while (sim.time() < until) sim.step();
  w.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  w.after = sim.result();
  w.steps = sim.steps() - w.first_step;
  w.broken_before = w.before["broken_facets"].get<long long>();
  w.broken_after = w.after["broken_facets"].get<long long>();
  return w;
}

double stage(const Window& w, const char* name) {
  return w.after["stage_seconds"][name].get<double>() - w.before["stage_seconds"][name].get<double>();
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 0;
  double fine = 0.75e-6, until = 30e-9, velocity = 300;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc || (a != "--fine" && a != "--until" && a != "--threads" && a != "--velocity")) {
      std::fprintf(stderr, "usage: bench_fracture [--fine M] [--until S] [--threads T] [--velocity V]\n");
      return 2;
    }
    const char* v = argv[++i];
    if (a == "--fine") fine = std::atof(v);
    if (a == "--until") until = std::atof(v);
    if (a == "--threads") threads = std::atoi(v);
    if (a == "--velocity") velocity = std::atof(v);
  }
  pdsfem::SimulationOptions options;
  options.threads = threads;
  pdsfem::Scene cracking = table2_cell(fine, velocity), elastic = cracking;
  elastic.fracture.enabled = false;
  // The same damping as the cracking run ("auto" damps only cracking leapfrog runs), so that the two
  // differ by fracture alone: the same step and the same damping pass.
  elastic.time.damping = pdsfem::damping_ratio(cracking);
  auto a = pdsfem::Simulation::create(cracking, options);
  auto b = pdsfem::Simulation::create(elastic, options);
  if (!a || !b) {
    std::fprintf(stderr, "%s\n", (!a ? a.status() : b.status()).to_string().c_str());
    return 1;
  }
  const nlohmann::json r = (*a)->result();
  std::printf("machine: %u hardware threads; run threads %d\n", std::thread::hardware_concurrency(),
              r["threads"].get<int>());
  std::printf("phi 25 um, d = 1 um, %.0f m/s, fine %.2f um: nodes %lld tets %lld dt %.3e s, time.damping %g\n",
              velocity, fine * 1e6, r["nodes"].get<long long>(), r["tets"].get<long long>(), r["dt"].get<double>(),
              r["damping"]["ratio"].get<double>());
  const Window crack = time_window(**a, -1, until);
  const Window calm = time_window(**b, crack.first_step, until);
  const double nodes = r["nodes"].get<double>();
  std::printf("cracking window: t = %.2f..%.2f ns, %lld steps, broken %lld -> %lld\n",
              crack.before["simulated_time"].get<double>() * 1e9, crack.after["simulated_time"].get<double>() * 1e9,
              crack.steps, crack.broken_before, crack.broken_after);
  double shares = 0;
  for (const char* name : {"forces", "integrate", "contact", "fracture", "observe"}) {
    shares += stage(crack, name);
    std::printf("  %-9s %8.3f s  %5.1f%%   (fracture off: %8.3f s)\n", name, stage(crack, name),
                100 * stage(crack, name) / crack.wall, stage(calm, name));
  }
  const double with = nodes * static_cast<double>(crack.steps) / crack.wall;
  const double without = nodes * static_cast<double>(calm.steps) / calm.wall;
  std::printf("fracture: %.1f%% of the step (target <= 20%%); untimed %.1f%%\n",
              100 * stage(crack, "fracture") / crack.wall, 100 * (crack.wall - shares) / crack.wall);
  std::printf("node-steps/s: %.3g cracking, %.3g fracture off: ratio %.2f (target >= 0.5)\n", with, without,
              with / without);
  return 0;
}

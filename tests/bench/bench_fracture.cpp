// Stage shares of the step during active cracking: the 25 um sphere at 300 m/s on the study's
// plate, meshed to about 200k nodes. Steps until the first break, then times the next
// `--steps N` (default 200) steps and prints each stage's share of them.
//   build/bin/bench_fracture [--steps N] [--fine SPACING_M] [--threads T]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "pdsfem/simulation.h"

int main(int argc, char** argv) {
  int steps = 200, threads = 0;
  double fine = 1.0e-6;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--steps")) steps = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--fine")) fine = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
  }
  pdsfem::Scene s;
  s.name = "bench_fracture";
  s.impactor.velocity = 300;
  s.mesh.fine_spacing = fine;
  s.mesh.coarse_spacing = 8e-6;
  s.time.end_time = 1e-6;
  pdsfem::SimulationOptions options;
  options.threads = threads;
  auto sim = pdsfem::Simulation::create(s, options);
  if (!sim) {
    std::fprintf(stderr, "%s\n", sim.status().to_string().c_str());
    return 1;
  }
  auto& run = **sim;
  nlohmann::json r = run.result();
  std::printf("machine: %u hardware threads; run threads %d\n", std::thread::hardware_concurrency(),
              r["threads"].get<int>());
  std::printf("nodes %lld tets %lld facets %lld dt %.3e s\n", r["nodes"].get<long long>(), r["tets"].get<long long>(),
              r["facets"].get<long long>(), r["dt"].get<double>());
  while (run.result()["broken_facets"].get<long long>() == 0 && run.time() < 30e-9)
    for (int k = 0; k < 10; ++k) run.step();
  const nlohmann::json before = run.result();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) run.step();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json after = run.result();
  std::printf("cracking window: t = %.2f..%.2f ns, %d steps, broken %lld -> %lld, %.2f s (%.2f ms/step)\n",
              before["simulated_time"].get<double>() * 1e9, after["simulated_time"].get<double>() * 1e9, steps,
              before["broken_facets"].get<long long>(), after["broken_facets"].get<long long>(), wall,
              1e3 * wall / steps);
  double shares = 0;
  for (const char* stage : {"forces", "integrate", "contact", "fracture", "observe"}) {
    const double sec = after["stage_seconds"][stage].get<double>() - before["stage_seconds"][stage].get<double>();
    shares += sec;
    std::printf("  %-9s %7.3f s  %5.1f%%\n", stage, sec, 100 * sec / wall);
  }
  const double cf = after["stage_seconds"]["contact"].get<double>() - before["stage_seconds"]["contact"].get<double>() +
                    after["stage_seconds"]["fracture"].get<double>() -
                    before["stage_seconds"]["fracture"].get<double>();
  std::printf("contact + fracture: %.1f%% of the step (target < 25%%); untimed %.1f%%\n", 100 * cf / wall,
              100 * (wall - shares) / wall);
  return 0;
}

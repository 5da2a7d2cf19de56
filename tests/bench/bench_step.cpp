// Throughput of the intact elastic step: node-steps per second for meshes of about 100k and 1M
// nodes, per scheme, on 1 and 2 threads, against the machine's memory bandwidth measured by a
// STREAM-style triad. The step is memory-bound, so the figure of merit is the share of the
// bandwidth it uses: bytes moved per node-step (from the data layout, stated below) times
// node-steps/s, over the triad's bytes/s. Median of 3 runs. Build in Release:
//   build/bin/bench_step [--scheme NAME] [--lanes 4|8] [nodes ...]
// NAME: leapfrog, forest_ruth, pefrl or bilateral (default all); --lanes: the force sweep's lane
// group (default the CPU's widest: 8 with AVX-512, else 4), to compare the two on one machine.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "graded_scene.h"
#include "integrate/scheme.h"
#include "integrate/stepper.h"
#include "machine.h"
#include "model/model.h"
#include "pdsfem/mesh.h"
#include "physics/elastic_force.h"

namespace {

using Clock = std::chrono::steady_clock;
using pdsfem::bench::median;

// Triad a = b + s c over arrays far larger than the caches; bytes/s counting 3 arrays moved.
double triad_bandwidth(int threads) {
  const std::int64_t n = 1 << 25;  // 3 x 256 MiB
  std::vector<double> a(n), b(n, 1.0), c(n, 2.0);
  omp_set_num_threads(threads);
  std::vector<double> times;
  for (int rep = 0; rep < 5; ++rep) {
    auto t0 = Clock::now();
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
    times.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  if (a[n / 2] != 7.0) std::abort();
  return 3.0 * 8.0 * static_cast<double>(n) / median(times);
}

pdsfem::Scene scene_for(double nodes) { return pdsfem::bench::graded_scene_with_nodes(nodes); }

// Bytes a leapfrog node-step moves at best: per tet 4 ids + 9 gradients + volume (96 B); per node
// the force zeroing and scatter (48 B), the displacement gather (24 B), the kick (read f, 1/m, v,
// write v: 96 B) and the drift (read u, v, write u: 72 B). Fourth-order schemes repeat the sweep.
double bytes_per_node_step(const pdsfem::model::Model& m, const pdsfem::integrate::SchemeTable& t) {
  const double tets_per_node = static_cast<double>(m.tets.size()) / static_cast<double>(m.nodes);
  const double sweep = tets_per_node * 96 + 48 + 24;
  int kicks = 0, drifts = 0;
  for (const auto& op : t.operations) (op.drift ? drifts : kicks)++;
  return t.force_evaluations * sweep + kicks * 96 + drifts * 72;
}

constexpr pdsfem::Scheme kSchemes[] = {pdsfem::Scheme::kLeapfrog, pdsfem::Scheme::kForestRuth, pdsfem::Scheme::kPefrl,
                                       pdsfem::Scheme::kBilateral};

void bench(double target, const std::string& only_scheme) {
  pdsfem::Scene scene = scene_for(target);
  pdsfem::MeshStats stats;
  auto mesh = pdsfem::build_mesh(scene, &stats);
  if (!mesh) {
    std::fprintf(stderr, "mesh failed: %s\n", mesh.status().to_string().c_str());
    std::exit(1);
  }
  pdsfem::model::Model m = pdsfem::model::build_model(scene, *mesh);
  std::printf("\nmesh: %lld nodes, %zu tets (%.2f tets/node)\n", static_cast<long long>(m.nodes), m.tets.size(),
              static_cast<double>(m.tets.size()) / static_cast<double>(m.nodes));
  std::printf("%-12s %7s %14s %12s %10s %10s\n", "scheme", "threads", "node-steps/s", "per core", "B/node-st",
              "BW share");
  for (pdsfem::Scheme scheme : kSchemes) {
    const auto& table = pdsfem::integrate::scheme_table(scheme);
    if (!only_scheme.empty() && only_scheme != table.name) continue;
    for (int threads : {1, 2}) {
      omp_set_num_threads(threads);
      std::vector<double> u(3 * m.nodes, 0.0), v(3 * m.nodes, 0.0), f(3 * m.nodes);
      for (std::int64_t i = 0; i < 3 * m.nodes; ++i) u[i] = 1e-12 * std::sin(static_cast<double>(i));
      bool valid = false;
      const int steps = std::max(3, static_cast<int>(2e7 / static_cast<double>(m.nodes) / table.force_evaluations));
      std::vector<double> rates;
      for (int rep = 0; rep < 3; ++rep) {
        auto t0 = Clock::now();
        for (int s = 0; s < steps; ++s)
          pdsfem::integrate::advance(table, 1e-12, m, {u.data(), v.data(), f.data(), &valid},
                                     [&] { pdsfem::physics::elastic_forces(m, u.data(), f.data()); });
        double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        rates.push_back(static_cast<double>(m.nodes) * steps / seconds);
      }
      const double rate = median(rates);
      const double bytes = bytes_per_node_step(m, table);
      static double bandwidth[3] = {0, triad_bandwidth(1), triad_bandwidth(2)};
      std::printf("%-12s %7d %14.3e %12.3e %10.0f %9.1f%%\n", table.name, threads, rate, rate / threads, bytes,
                  100 * rate * bytes / bandwidth[threads]);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<double> targets;
  std::string only_scheme;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--scheme" && i + 1 < argc) {
      only_scheme = argv[++i];
      bool known = false;
      for (pdsfem::Scheme s : kSchemes) known = known || only_scheme == pdsfem::integrate::scheme_table(s).name;
      if (!known) {
        std::fprintf(stderr, "--scheme: unknown scheme %s (leapfrog, forest_ruth, pefrl, bilateral)\n",
                     only_scheme.c_str());
        return 2;
      }
    } else if (arg == "--lanes" && i + 1 < argc) {
      const int lanes = std::atoi(argv[++i]);
      if (!pdsfem::physics::set_force_sweep_lanes(lanes) || lanes == 0) {
        std::fprintf(stderr, "--lanes: 4, or 8 where the CPU has AVX-512; got %s\n", argv[i]);
        return 2;
      }
    } else if (arg.find_first_not_of("0123456789.e+") == std::string::npos) {
      targets.push_back(std::atof(arg.c_str()));
    } else {
      std::fprintf(stderr,
                   "usage: bench_step [--scheme leapfrog|forest_ruth|pefrl|bilateral] [--lanes 4|8] [nodes ...]\n");
      return 2;
    }
  }
  if (targets.empty()) targets = {1e5, 1e6};
  std::printf("machine: %s, %u cores\n", pdsfem::bench::cpu_model().c_str(), pdsfem::bench::cores());
  std::printf("triad bandwidth: 1 thread %.2f GB/s, 2 threads %.2f GB/s\n", triad_bandwidth(1) / 1e9,
              triad_bandwidth(2) / 1e9);
  std::printf("force sweep: %d tets a lane group\n", pdsfem::physics::force_sweep_lanes());
  for (double t : targets) bench(t, only_scheme);
  return 0;
}

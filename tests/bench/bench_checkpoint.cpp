// Checkpoint cost: wall time of one Simulation::write_checkpoint (HDF5 write, CRCs, trailer, fsync,
// rename, folder fsync, pruning) and of reading and verifying it back, for about 100k and 1M
// nodes; bytes per node and write bandwidth; and the default interval's overhead as a share of
// run time (write time / (interval + write time)). Median of 3. The meshes are the graded 25 um
// sphere scenes of bench_step. Build in Release:
//   build/bin/bench_checkpoint [--dir DIR] [nodes ...]     (DIR defaults to ./bench_checkpoint.tmp)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "graded_scene.h"
#include "io/checkpoint.h"
#include "machine.h"
#include "pdsfem/simulation.h"

namespace {

using Clock = std::chrono::steady_clock;
using pdsfem::bench::median;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

pdsfem::Scene scene_for(double nodes) { return pdsfem::bench::graded_scene_with_nodes(nodes); }

void bench(double target, const std::string& dir) {
  pdsfem::Scene scene = scene_for(target);
  auto t_setup = Clock::now();
  auto sim = pdsfem::Simulation::create(scene, {});
  if (!sim) {
    std::fprintf(stderr, "create failed: %s\n", sim.status().to_string().c_str());
    std::exit(1);
  }
  const double setup = seconds_since(t_setup);
  const long long nodes = (*sim)->result()["nodes"].get<long long>();
  const long long facets = (*sim)->result()["facets"].get<long long>();
  const int steps = 10;
  auto t_steps = Clock::now();
  for (int i = 0; i < steps; ++i) (*sim)->step();
  const double step_seconds = seconds_since(t_steps) / steps;

  std::filesystem::remove_all(dir);
  std::vector<double> write, read;
  std::uintmax_t bytes = 0;
  for (int rep = 0; rep < 3; ++rep) {
    (*sim)->step();  // a new step, so each write is a new file
    auto t0 = Clock::now();
    pdsfem::Status st = (*sim)->write_checkpoint(dir);
    write.push_back(seconds_since(t0));
    if (!st) {
      std::fprintf(stderr, "write failed: %s\n", st.to_string().c_str());
      std::exit(1);
    }
    const std::string path = dir + "/" + pdsfem::io::checkpoint_file_name((*sim)->steps());
    bytes = std::filesystem::file_size(path);
    t0 = Clock::now();
    auto c = pdsfem::io::read_checkpoint_file(path);
    read.push_back(seconds_since(t0));
    if (!c) std::exit(1);
  }
  const double w = median(write), r = median(read);
  const double interval = scene.output.checkpoint_interval;
  std::printf("\n%lld nodes, %lld facets (setup %.1f s, %.4f s/step)\n", nodes, facets, setup, step_seconds);
  std::printf("  file %.1f MB, %.1f bytes/node\n", bytes / 1e6, static_cast<double>(bytes) / nodes);
  std::printf("  write %.3f s (median of 3: %.3f %.3f %.3f), %.0f MB/s\n", w, write[0], write[1], write[2],
              bytes / w / 1e6);
  std::printf("  read+verify %.3f s, %.0f MB/s\n", r, bytes / r / 1e6);
  std::printf("  default interval %.0f s: overhead %.3f%% of run time (= %.0f steps between checkpoints)\n", interval,
              100 * w / (interval + w), interval / step_seconds);
  std::filesystem::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "bench_checkpoint.tmp";
  std::vector<double> targets;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--dir") == 0 && i + 1 < argc)
      dir = argv[++i];
    else
      targets.push_back(std::atof(argv[i]));
  }
  if (targets.empty()) targets = {1e5, 1e6};
  std::printf("machine: %s, %u cores; folder %s\n", pdsfem::bench::cpu_model().c_str(), pdsfem::bench::cores(),
              std::filesystem::absolute(dir).c_str());
  for (double t : targets) bench(t, dir);
}

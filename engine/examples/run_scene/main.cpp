// Runs one scene with the pdsfem library and prints the peak force against Hertz theory.
#include <cstdio>

#include "pdsfem/simulation.h"

int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: run_scene SCENE.json\n"), 2;
  auto scene = pdsfem::scene_from_file(argv[1]);
  if (!scene) return std::fprintf(stderr, "%s\n", scene.status().to_string().c_str()), scene.status().exit_code();
  auto sim = pdsfem::Simulation::create(*scene, {});
  if (!sim) return std::fprintf(stderr, "%s\n", sim.status().to_string().c_str()), sim.status().exit_code();
  if (auto st = (*sim)->run(); !st) return std::fprintf(stderr, "%s\n", st.to_string().c_str()), st.exit_code();
  nlohmann::json r = (*sim)->result();
  std::printf("%lld nodes, %lld steps: peak force %.4g N (Hertz %.4g N), state %s\n", r["nodes"].get<long long>(),
              r["steps"].get<long long>(), r["peak_force"].get<double>(), r["hertz_peak_force"].get<double>(),
              r["state_hash"].get<std::string>().c_str());
  return 0;
}

// Test helper: runs a scene to its end in this process and returns its result document; a scene
// that fails to set up or to run fails the calling test.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "engine/parallel_paths.h"
#include "pdsfem/simulation.h"

namespace pdsfem::testing {

inline nlohmann::json run_scene(const Scene& scene, int threads = 0, sim::State* final = nullptr) {
  SimulationOptions options;
  options.threads = threads;
  auto sim = Simulation::create(scene, options);
  EXPECT_TRUE(sim.is_ok()) << sim.status().to_string();
  if (!sim) return {};
  Status st = (*sim)->run();
  EXPECT_TRUE(st.is_ok()) << st.to_string();
  if (final) {
    const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) /
                                      ("pdsfem_state_" + std::to_string(::getpid()) + "_" + std::to_string(threads));
    std::filesystem::create_directories(dir);
    *final = final_state(**sim, dir.string());
    std::filesystem::remove_all(dir);
  }
  return (*sim)->result();
}

// The result without the fields that measure the machine rather than the run: two runs of one
// scene must agree on everything else bit for bit.
inline nlohmann::json comparable_result(nlohmann::json r) {
  for (const char* k : {"wall_time", "setup_time", "threads", "node_steps_per_second", "stage_seconds"}) r.erase(k);
  if (r.contains("pictures")) r["pictures"].erase("seconds");
  return r;
}

}  // namespace pdsfem::testing

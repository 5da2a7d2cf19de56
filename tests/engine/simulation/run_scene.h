// Test helper: runs a scene to its end in this process and returns its result document; a scene
// that fails to set up or to run fails the calling test.
#pragma once

#include <gtest/gtest.h>

#include "pdsfem/simulation.h"

namespace pdsfem::testing {

inline nlohmann::json run_scene(const Scene& scene, int threads = 0) {
  SimulationOptions options;
  options.threads = threads;
  auto sim = Simulation::create(scene, options);
  EXPECT_TRUE(sim.is_ok()) << sim.status().to_string();
  if (!sim) return {};
  Status st = (*sim)->run();
  EXPECT_TRUE(st.is_ok()) << st.to_string();
  return (*sim)->result();
}

}  // namespace pdsfem::testing

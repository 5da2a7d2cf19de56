// Test helper: what a determinism test needs so that it can fail. The engine runs a loop on one
// thread below a size cut-off, whatever the thread count; a 1-against-2-thread comparison on a
// smaller mesh compares the serial path with itself. This header names the cut-offs, measures how
// many of a run's steps evaluated a crack front large enough for the parallel candidate loop, and
// asserts both for a test's scene.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>

#include "io/checkpoint.h"
#include "model/model.h"
#include "pdsfem/mesh.h"
#include "pdsfem/simulation.h"
#include "physics/fracture.h"

namespace pdsfem::testing {

// The engine's serial cut-offs, copied because they are private to their files: the force sweep
// (physics/elastic_force.cpp) runs in parallel from kParallelNodes nodes, the kick and drift
// (integrate/stepper.cpp) above kParallelDofs dofs, the candidates' releases
// (physics/fracture.cpp) above kParallelCandidates candidates, their tets' stresses
// (physics/griffith.cpp, TetStressCache) above kParallelCachedTets tets, the step's shared stress
// pass over the nucleation region (TetStressCache::book_and_filter) above kParallelPassTets, the
// nucleation candidates' collection from that region's flagged tets (Fracture) from
// kParallelCollectionTets tets, and ordered sums (physics/ordered_sum.h, the energies) above kParallelSumTerms terms.
// Raising one in the engine means raising it here, or these tests silently test the serial path again.
constexpr std::int64_t kParallelNodes = 10000;
constexpr std::int64_t kParallelDofs = 30000;
constexpr std::int64_t kParallelCandidates = 2048;
constexpr std::int64_t kParallelCachedTets = 4096;
constexpr std::int64_t kParallelPassTets = 16 * 1024;
constexpr std::int64_t kParallelCollectionTets = 16384;
constexpr std::int64_t kParallelSumTerms = 4 * 4096;

// The node count the determinism tests ask for: a margin above every node and dof cut-off.
constexpr std::int64_t kDeterminismNodes = 12000;

// A fracture-free impact (25 um sphere, 100 m/s) on a 40 x 30 x 30 um plate of uniform 1.2 um
// spacing: about 21,000 nodes, so the force sweep, the stepper and both energy sums run in
// parallel on 2 threads. 10 ns is about 330 steps: the contact has started and waves cross it.
inline Scene parallel_elastic_scene() {
  Scene s;
  s.name = "parallel-elastic";
  s.plate.size = {40e-6, 30e-6, 30e-6};
  s.impactor.edge_distance = 15e-6;
  s.mesh.fine_spacing = 1.2e-6;
  s.mesh.coarse_spacing = 1.2e-6;
  s.fracture.enabled = false;
  s.time.end_time = 10e-9;
  s.output.pictures = false;
  return s;
}

// A cracking impact (25 um sphere, 300 m/s, 5 um from the chipping wall) on the same plate,
// graded from 0.8 um to 2 um within 10 um of the impact: about 15,500 nodes, and within a few
// nanoseconds its crack front holds more candidates than the gather's cut-off (the tests assert
// both). 5 ns is about 120 steps. It breaks by the energy condition alone on the whole release
// (no tensile strength, the opening test), which grows fronts of thousands of boundaries; the
// default criterion breaks far fewer here.
inline Scene parallel_fracture_scene() {
  Scene s;
  s.name = "parallel-fracture";
  s.plate.size = {40e-6, 30e-6, 30e-6};
  s.impactor.velocity = 300;
  s.impactor.edge_distance = 5e-6;
  s.mesh.fine_spacing = 0.8e-6;
  s.mesh.coarse_spacing = 2e-6;
  s.mesh.fine_radius = 10e-6;
  s.mesh.grading = 0.3;
  s.time.end_time = 5e-9;
  s.output.pictures = false;
  s.glass.tensile_strength = 0;
  s.fracture.release = ReleaseMode::kTotal;
  s.fracture.compression_test = CompressionTest::kOpening;
  return s;
}

// Which steps of a run held a crack front of more candidates than the parallel
// gather's cut-off. The front a step evaluates is the set of intact boundaries sharing a tet with
// a boundary broken before that step (fracture.h); it is rebuilt here from the break log with the
// engine's own Fracture::restore.
struct FrontCoverage {
  std::int64_t largest_front = 0;   // candidates of the largest front in the window
  std::int64_t parallel_steps = 0;  // steps in the window whose front exceeds kParallelCandidates
};

inline FrontCoverage front_coverage(const Scene& scene, const sim::State& state, std::int64_t after_step) {
  FrontCoverage out;
  Result<Mesh> mesh = build_mesh(scene);
  EXPECT_TRUE(mesh.is_ok()) << mesh.status().to_string();
  if (!mesh) return out;
  model::Model m = model::build_model(scene, *mesh);
  physics::Fracture fracture(m, physics::FractureSettings{});
  std::vector<std::uint8_t> broken(m.edges.size(), 0);
  std::size_t next = 0;
  // The broken set changes only at break steps: walk them, and charge each set's front to the
  // steps that evaluated it, (this break step, next break step].
  std::int64_t from = 0;
  while (from < state.step) {
    while (next < state.break_step.size() && state.break_step[next] <= from) broken[state.break_edge[next++]] = 1;
    const std::int64_t until = next < state.break_step.size() ? state.break_step[next] : state.step;
    fracture.restore(broken);
    const std::int64_t front = fracture.front_size();
    for (std::int64_t s = std::max(from, after_step) + 1; s <= until; ++s) {
      out.largest_front = std::max(out.largest_front, front);
      if (front > kParallelCandidates) out.parallel_steps += 1;
    }
    from = until;
  }
  return out;
}

// The state of a finished simulation, through its checkpoint (the one public way to read it).
inline sim::State final_state(Simulation& sim, const std::string& dir) {
  EXPECT_TRUE(sim.write_checkpoint(dir).is_ok());
  Result<io::Checkpoint> c = io::read_checkpoint_file(dir + "/" + io::checkpoint_file_name(sim.steps()));
  EXPECT_TRUE(c.is_ok()) << c.status().to_string();
  return c ? c->state : sim::State{};
}

// Fails the calling test unless a run of `nodes` nodes takes the parallel force, release, stepper
// and energy-sum paths.
inline void expect_parallel_model(std::int64_t nodes, std::int64_t tets) {
  EXPECT_GE(nodes, kDeterminismNodes);
  EXPECT_GT(nodes, kParallelNodes);
  EXPECT_GT(3 * nodes, kParallelDofs);
  EXPECT_GT(tets, kParallelSumTerms);
}

}  // namespace pdsfem::testing

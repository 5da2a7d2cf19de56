// Running a scene from C++: build the mesh and model, step until the run ends, read the result.
//
//   auto scene = pdsfem::scene_from_file("scene.json");
//   auto sim = pdsfem::Simulation::create(*scene, {});
//   pdsfem::Status s = (*sim)->run();
//   std::cout << (*sim)->result().dump(2);
//
// No exception leaves these functions; failures come back as Status values.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "pdsfem/mesh.h"
#include "pdsfem/ranks.h"
#include "pdsfem/scene.h"
#include "pdsfem/status.h"

namespace pdsfem {

struct Progress {
  double fraction = 0;        // simulated time / end time
  double simulated_time = 0;  // s
  double end_time = 0;        // s
  std::int64_t step = 0;
  double steps_per_second = 0;  // wall-clock rate of the run so far
  double eta_seconds = 0;       // to end_time at that rate (the run may stop earlier when quiet)
  std::int64_t broken_facets = 0;
  double contact_force = 0;  // N, smoothed
};

struct SimulationOptions {
  int threads = 0;                 // 0: OpenMP's default
  std::string out_dir;             // where result.json and artifacts go; empty: nowhere
  double progress_interval = 0.5;  // wall seconds between progress callbacks
  std::function<void(const Progress&)> on_progress;
  std::function<void(const nlohmann::json&)> on_event;  // checkpoint written, run done, ...
  // Also checkpoint every this many steps (0: only on the scene's wall-clock interval); for tests.
  std::int64_t checkpoint_every_steps = 0;
  // Leave the pictures to `pdsfem render DIR` (result.json says "pending"), so that drawing them is
  // off the run's critical path (the daemon draws them when no run waits for a slot).
  bool defer_pictures = false;
  // A folder of set-up results that runs share (io/mass_split_cache.h: the dt bound's balanced
  // mass split, by model); empty: none. The runs' bits are the same with it and without.
  std::string cache_dir;
  // The ranks of a run split over processes (pdsfem/ranks.h; docs/parallel.md); null or one rank:
  // this process runs the whole scene. Every rank creates the Simulation from the same scene or
  // run folder; rank 0 alone writes files and reports progress and events.
  std::shared_ptr<Ranks> ranks;
};

class Simulation {
 public:
  static Result<std::unique_ptr<Simulation>> create(const Scene& scene, const SimulationOptions& options);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Advances one time step (all stages).
  void step();
  // Steps until the run ends (end time or quiet), then writes the outputs when out_dir is set.
  Status run();
  // Requests a clean stop at the next step boundary (signal-safe). run() then writes a checkpoint
  // (when out_dir is set) and returns kInterrupted.
  void request_stop();

  // Writes DIR/ckpt-<step>.h5 crash-safely (io/checkpoint_format.md), keeps the newest
  // output.keep_checkpoints and reports {"event":"checkpoint","step","path"} once it is durable.
  Status write_checkpoint(const std::string& dir);
  // Continues the run in `dir` (which becomes options.out_dir) from its newest checkpoint that
  // verifies; each one skipped is reported as {"event":"checkpoint_skipped","path","reason"}. No
  // checkpoint at all: kInvalidInput; none usable: kCorrupt, listing why.
  static Result<std::unique_ptr<Simulation>> resume(const std::string& dir, const SimulationOptions& options);

  // The result document (DESIGN.md "Interfaces"); complete after run().
  nlohmann::json result() const;
  // Hex digest of the displacements, velocities, broken set and sphere state. In a run over ranks
  // each rank holds the whole state only after run() (and at its checkpoints); between step()s it
  // holds its own nodes', so hash after run().
  std::string state_hash() const;

  double time() const;
  double dt() const;
  std::int64_t steps() const;
  const Scene& scene() const;

  struct Impl;
  // The engine's private state (engine/src/simulation/simulation_impl.h), for the engine's own
  // probes and tests that step its stages one by one; users have no use for it.
  Impl& internals() { return *impl_; }

 private:
  explicit Simulation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace pdsfem

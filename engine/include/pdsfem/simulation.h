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
#include <string>

#include <nlohmann/json.hpp>

#include "pdsfem/mesh.h"
#include "pdsfem/scene.h"
#include "pdsfem/status.h"

namespace pdsfem {

struct Progress {
  double fraction = 0;          // simulated time / end time
  double simulated_time = 0;    // s
  double end_time = 0;          // s
  std::int64_t step = 0;
  double steps_per_second = 0;  // wall-clock rate of the run so far
  double eta_seconds = 0;       // to end_time at that rate (the run may stop earlier when quiet)
  std::int64_t broken_facets = 0;
  double contact_force = 0;     // N, smoothed
};

struct SimulationOptions {
  int threads = 0;          // 0: OpenMP's default
  std::string out_dir;      // where result.json and artifacts go; empty: nowhere
  double progress_interval = 0.5;  // wall seconds between progress callbacks
  std::function<void(const Progress&)> on_progress;
  std::function<void(const nlohmann::json&)> on_event;  // checkpoint written, run done, ...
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
  // Requests a clean stop at the next step boundary (signal-safe).
  void request_stop();

  // The result document (DESIGN.md "Interfaces"); complete after run().
  nlohmann::json result() const;
  // Hex digest of the displacements, velocities, broken set and sphere state.
  std::string state_hash() const;

  double time() const;
  double dt() const;
  std::int64_t steps() const;
  const Scene& scene() const;

  struct Impl;

 private:
  explicit Simulation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace pdsfem

// Simulation::run: step until the run ends, report progress on the wall clock (which never
// touches the state), then write result.json and the histories into the run folder.
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <sstream>

#include "analysis/hertz.h"
#include "analysis/run_artifacts.h"
#include "io/atomic_file.h"
#include "io/checkpoint.h"
#include "simulation/simulation_impl.h"

namespace pdsfem {

std::vector<double> smoothed_force(const Simulation::Impl& s);

namespace {

using Clock = std::chrono::steady_clock;

Progress progress_of(const Simulation::Impl& s, double elapsed) {
  Progress p;
  p.simulated_time = s.state.time;
  p.end_time = s.scene.time.end_time;
  p.fraction = std::min(1.0, s.state.time / s.scene.time.end_time);
  p.step = s.state.step;
  p.steps_per_second = elapsed > 0 ? static_cast<double>(s.state.step) / elapsed : 0;
  const double steps_left = (s.scene.time.end_time - s.state.time) / s.dt;
  p.eta_seconds = p.steps_per_second > 0 ? std::max(0.0, steps_left / p.steps_per_second) : 0;
  p.broken_facets = s.state.broken_count;
  p.contact_force = s.state.force_history.empty() ? 0 : s.state.force_history.back();
  return p;
}

Status write_histories(const Simulation::Impl& s, const std::string& dir) {
  const analysis::HertzImpact hertz = analysis::hertz_impact(s.scene);
  const std::vector<double> smooth = smoothed_force(s);
  std::ostringstream force;
  force.precision(10);
  force << "time_s,force_raw_N,force_smoothed_N,hertz_force_N\n";
  const double t0 = std::max(0.0, s.state.first_contact_time - s.dt);
  for (std::size_t i = 0; i < s.state.force_history.size(); ++i) {
    double t = static_cast<double>(i + 1) * s.dt;
    force << t << ',' << s.state.force_history[i] << ',' << smooth[i] << ',' << analysis::hertz_force(hertz, t - t0)
          << '\n';
  }
  Status st = io::write_file_atomically(dir + "/force.csv", force.str());
  if (!st) return st;
  std::ostringstream energy;
  energy.precision(12);
  energy << "time_s,kinetic_glass_J,kinetic_sphere_J,strain_J,fracture_J,contact_loss_J,break_loss_J,damping_loss_J\n";
  for (const auto& e : s.state.energy_history)
    energy << e.time << ',' << e.kinetic_glass << ',' << e.kinetic_sphere << ',' << e.strain << ',' << e.fracture << ','
           << e.contact_loss << ',' << e.break_loss << ',' << e.damping_loss << '\n';
  return io::write_file_atomically(dir + "/energy.csv", energy.str());
}

// Test-only (PDSFEM_FAULT=stop_at_step:N, io/checkpoint_format.md): the step after which the process
// reports {"event": "fault_stopped"} and stops itself (SIGSTOP), so that a test's SIGKILL lands at
// exactly that step, however loaded the machine; -1 when not asked.
std::int64_t fault_stop_step() {
  static const std::int64_t step = io::fault_number("stop_at_step");
  return step;
}

}  // namespace

Status Simulation::run() {
  Impl& s = *impl_;
  const auto start = Clock::now();
  auto last_report = start, last_checkpoint = start;
  while (!s.finished()) {
    // A decomposed run's ranks decide together: a stop asked of any of them stops all.
    if (s.any_rank(s.stop_requested.load())) {
      s.run_seconds += std::chrono::duration<double>(Clock::now() - start).count();
      std::string where = "stopped on request at step " + std::to_string(s.state.step);
      if (s.options.out_dir.empty()) return Status(ErrorCode::kInterrupted, where);
      Status st = s.checkpoint();
      if (!st) return Status(st.code(), where + ", but the checkpoint failed: " + st.message());
      return Status(ErrorCode::kInterrupted, where + "; checkpoint " + s.last_checkpoint_path +
                                                 "; continue with: pdsfem run --resume " + s.options.out_dir);
    }
    step();
    if (!s.failure) {
      s.run_seconds += std::chrono::duration<double>(Clock::now() - start).count();
      return s.failure;
    }
    const auto now = Clock::now();
    // Checkpoints read the state only; the wall clock decides when, never what (rank 0's clock,
    // in a decomposed run).
    const bool due = s.checkpoint_due(std::chrono::duration<double>(now - last_checkpoint).count());
    if (s.any_rank(due && s.writes_files())) {
      Status st = s.checkpoint();
      if (!st) return st;
      last_checkpoint = Clock::now();
    }
    if (s.options.on_progress &&
        std::chrono::duration<double>(now - last_report).count() >= s.options.progress_interval) {
      s.options.on_progress(progress_of(s, std::chrono::duration<double>(now - start).count()));
      last_report = now;
    }
    if (s.state.step == fault_stop_step()) {  // after the step's checkpoint, if one was due
      if (s.options.on_event) s.options.on_event({{"event", "fault_stopped"}, {"step", s.state.step}});
      std::fflush(nullptr);
      ::raise(SIGSTOP);
    }
  }
  s.sample_energy();
  s.gather_state();
  s.report_decomposition();
  s.run_seconds += std::chrono::duration<double>(Clock::now() - start).count();
  if (s.options.on_progress) s.options.on_progress(progress_of(s, s.run_seconds));
  if (!s.options.out_dir.empty() && s.writes_files()) {
    const auto t0 = Clock::now();
    Status st = io::make_directories(s.options.out_dir);
    if (st) st = write_histories(s, s.options.out_dir);
    s.seconds.output += std::chrono::duration<double>(Clock::now() - t0).count();
    // Crack surface files, result.json and the pictures (analysis/run_artifacts.h).
    if (st)
      st = analysis::write_run_artifacts(s.options.out_dir, s.model, s.state.broken, s.scene, result(),
                                         s.options.defer_pictures);
    if (!st) return st;
  }
  if (s.options.on_event) s.options.on_event({{"event", "done"}, {"stop_reason", s.stop_reason}});
  return Status::ok();
}

}  // namespace pdsfem

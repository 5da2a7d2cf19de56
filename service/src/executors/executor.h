// The executor seam: where and how one attempt of a job runs. The job runner (job_runner.h) owns
// the steps that are the same everywhere (claim a job, prepare its attempt folder, record, read
// progress, end the attempt, cancel); an executor owns the rest: start a run, watch it, stop it.
// Two implement it: local child processes (local_executor.h) and Slurm batch jobs
// (slurm_executor.h).
//
// The contract every executor keeps:
// - The run is `ENGINE run` on the attempt folder: resuming when it holds an earlier run's files
//   (`run --resume FOLDER`; a resume refused with exit 2 starts afresh), else from FOLDER/scene.json.
// - The run's stdout, the engine's JSON progress lines, is appended to FOLDER/progress.jsonl and
//   its stderr to FOLDER/stderr.log: the runner reads progress from the file, whatever runs it.
// - A handle names the run for as long as the store keeps the attempt: the store keys an attempt
//   by (executor name, handle), so a restarted daemon finds the run again.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "pdsfem/status.h"

namespace pdsfem::service {

struct AttemptLaunch {
  std::string folder;  // absolute: scene.json is there, and the run's files go there
  std::string engine;  // the pdsfem executable, as the executor's machines see it
  int threads = 1;
  std::string name;  // unique to the attempt, for people and for finding a run again ("pdsfem-a<id>")
  // MPI ranks of the run (docs/parallel.md); above 1, `mpi_engine` (pdsfem-mpi) runs it, each rank
  // with `threads` threads: under mpirun (local executor) or srun (in the Slurm batch job).
  int ranks = 1;
  std::string mpi_engine;
  // The folder of set-up results the runs share (`pdsfem run --cache`: the dt bound's mass split,
  // by mesh), as the executor's machines see it; empty: none.
  std::string cache;
};

// How a run ended, as the executor saw it. The runner turns it into the attempt's end.
enum class RunEndKind {
  kExited,       // the run ended by itself: exit_code (negative: killed by that signal)
  kCanceled,     // stopped by a cancel: the runner's own, or someone else's (scancel)
  kLost,         // the run's machine or the scheduler lost it (node failure, preemption, purged
                 // record): not the run's fault, so requeued without counting a failure
  kOutOfMemory,  // killed for exceeding its memory
  kTimeLimit,    // killed at its time limit without having been requeued
};

// The exit status of a run that its time limit stopped again and again before it got past one
// step (the Slurm batch script's refusal to requeue it once more): retrying it as it is cannot help.
constexpr int kExitStalledAtTimeLimit = 4;

struct RunObservation {
  enum class Phase { kWaiting, kRunning, kEnded } phase = Phase::kWaiting;
  std::string executor_state;  // the executor's own word for it ("PENDING", "RUNNING", "NODE_FAIL", ...)
  RunEndKind end = RunEndKind::kExited;
  int exit_code = 0;
  std::string detail;      // for people, when it ended
  std::string new_handle;  // not empty: the run goes on under this handle from now on
};

struct WatchedRun {
  std::string handle;
  std::string folder;
};

class Executor {
 public:
  virtual ~Executor() = default;
  // The store's name for runs of this executor: "local", "slurm".
  virtual std::string name() const = 0;
  // Whether runs outlive the daemon. A daemon that starts finds the runs of the one before: it
  // adopts those that outlive it (their handles stay valid) and stops the others.
  virtual bool runs_outlive_daemon() const = 0;
  // Whether a start that failed may succeed later (a scheduler's controller restarting): the job
  // is then requeued, not failed.
  virtual bool start_failures_are_transient() const = 0;
  // Starts a run; the handle that names it.
  virtual Result<std::string> start(const AttemptLaunch& launch) = 0;
  // Where each watched run stands, asked once for all of them (a scheduler is one query, not one a
  // job). A run missing from the answer could not be asked about this time: ask again later.
  virtual std::map<std::string, RunObservation> watch(const std::vector<WatchedRun>& runs) = 0;
  // Asks the run to stop (SIGTERM: it checkpoints and exits); calling it again is harmless.
  virtual void cancel(const std::string& handle) = 0;
  // Stops it now (SIGKILL), after cancel's grace has passed.
  virtual void kill(const std::string& handle) = 0;
  // A run of a dead daemon that had no handle recorded yet (the daemon died while starting it):
  // its handle, found by AttemptLaunch::name, or empty when no such run exists.
  virtual Result<std::string> find(const std::string& name) = 0;
  // Stops a run of a dead daemon that does not outlive it; true once it is gone.
  virtual bool stop_orphan(const std::string& handle) = 0;
};

}  // namespace pdsfem::service

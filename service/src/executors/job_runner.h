// The job runner: the daemon's one thread that drives runs through an Executor (executor.h). It
// claims queued jobs up to `jobs` runs at once, prepares each attempt's folder, starts the run,
// watches it, reads its progress from FOLDER/progress.jsonl, renews the lease, cancels on request
// and ends the attempt in the store. Pictures are off the runs' critical path: when no queued job
// waits, free slots draw the pictures of finished runs (`ENGINE render DIR`) on this machine,
// oldest first, each once.
//
// Folders: DATA/jobs/<key>/attempt-<n>/ holds scene.json, the run's output and checkpoints,
// progress.jsonl and stderr.log. A new attempt starts with copies of the previous attempt's
// regular files (never links), so its run resumes from their checkpoints while each attempt keeps
// its own folder.
//
// At start (recover) the runner settles what a dead daemon left: it adopts the live runs of an
// executor whose runs outlive the daemon (Slurm), stops the others (local children) and requeues
// their jobs. At stop, local runs are asked to checkpoint and stop, and their jobs requeued;
// Slurm runs go on, for the next daemon to adopt.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <thread>

#include "executors/child_process.h"
#include "executors/executor.h"
#include "executors/progress_file.h"
#include "store/sqlite_store.h"

namespace pdsfem::service {

struct RunnerConfig {
  std::string engine;    // the pdsfem executable
  std::string data_dir;  // jobs/ is created under it
  int jobs = 1;          // runs at once (submitted at once, for a scheduler)
  int threads_per_job = 1;
  int ranks_per_job = 1;   // above 1: mpirun of mpi_engine (the local executor)
  std::string mpi_engine;  // pdsfem-mpi
  std::string owner;       // this daemon's lease owner id
  double lease_seconds = 30;
  double heartbeat_seconds = 2;
  double cancel_grace_seconds = 10;  // SIGTERM, then SIGKILL after this long
  double poll_seconds = 0.2;         // how often runs' progress files are read
  double watch_seconds = 0.2;        // how often the executor is asked where its runs stand
  int render_slots = 0;              // pictures drawn at once here; 0: as many as `jobs`
};

struct ExecutorCounters {
  std::atomic<std::int64_t> started{0}, succeeded{0}, failed{0}, canceled{0}, resumed{0};
  std::atomic<int> running{0};
};

class JobRunner {
 public:
  JobRunner(JobStore& store, Executor& executor, RunnerConfig config)
      : store_(store), executor_(executor), config_(std::move(config)) {}
  ~JobRunner() { stop(); }
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Settles the attempts of a dead daemon (see above); call before start().
  Status recover();
  void start();
  // Stops the thread: local runs are asked to stop (SIGTERM: they write a checkpoint), killed
  // after the grace period, and their jobs requeued; runs that outlive the daemon go on.
  void stop();
  const ExecutorCounters& counters() const { return counters_; }

 private:
  struct Run {
    Claim claim;
    std::string handle, folder, mode;
    ProgressFile progress;
    bool running = false;  // the executor's last word: running (else waiting)
    std::string executor_state;
    double term_sent_at = 0;  // steady seconds; 0: not sent
    bool kill_sent = false;
    bool canceling = false;
    double last_progress_write = 0;
    std::optional<Progress> pending_progress;  // the newest line not yet written
  };
  struct Render {
    ChildProcess process;
    std::int64_t job_id = 0;
    std::string folder;
    double started_at = 0, term_sent_at = 0;  // steady seconds
  };

  void loop();
  void claim_and_start();
  void start_attempt(const Claim& claim);
  bool start_render();  // false: nothing to draw
  void reap_renders();
  void finish_render(Render& render, int wait_status);
  static void report_store(const Status& s, std::int64_t job_id);  // logs a store error of the pictures path
  void read_progress(Run& run);
  void stop_unrecorded(Run& run);  // a run whose start the store could not record
  void handle_line(Run& run, const std::string& line);
  void check_cancels(double now);
  void watch_runs();
  void finish(Run& run, const RunObservation& end);
  void shut_down();
  std::string attempt_name(const Claim& claim) const;
  std::string attempt_folder(const std::string& key, int number) const;
  std::string prepare_folder(const Claim& claim, bool& copied, Status& status);
  int render_slots() const { return config_.render_slots > 0 ? config_.render_slots : config_.jobs; }

  JobStore& store_;
  Executor& executor_;
  RunnerConfig config_;
  ExecutorCounters counters_;
  std::map<std::string, Run> runs_;  // by handle
  std::map<pid_t, Render> renders_;
  std::atomic<bool> stopping_{false};
  double claim_paused_until_ = 0;  // steady seconds: after a scheduler did not take a job
  std::thread thread_;
};

}  // namespace pdsfem::service

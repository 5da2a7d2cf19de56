// The local executor: runs up to `jobs` engine runs at once as child processes
// (`ENGINE run SCENE --out DIR --threads N --progress json --defer-pictures`, or `run --resume DIR`
// when an earlier attempt of the job left files to resume from). Pictures are off the runs'
// critical path: a slot that no queued job can take draws the pictures of a finished one
// (`ENGINE render DIR`), oldest first, each once. One thread does all of it (claims, starts,
// reads progress lines, renews the lease, cancels, reaps), so every child's PR_SET_PDEATHSIG is
// tied to a thread that lives as long as the executor.
//
// Folders: DATA/jobs/<key>/attempt-<n>/ holds scene.json, the run's output and checkpoints,
// stdout.log and stderr.log. A new attempt starts with copies of the previous attempt's regular
// files (never links), so `--resume` finds its checkpoints while each attempt keeps its own folder.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <thread>

#include "child_process.h"
#include "sqlite_store.h"

namespace pdsfem::service {

struct ExecutorConfig {
  std::string engine;    // the pdsfem executable
  std::string data_dir;  // jobs/ is created under it
  int jobs = 1;          // concurrent runs
  int threads_per_job = 1;
  std::string owner;  // this daemon's lease owner id
  double lease_seconds = 30;
  double heartbeat_seconds = 2;
  double cancel_grace_seconds = 10;  // SIGTERM, then SIGKILL after this long
  double poll_seconds = 0.2;
};

struct ExecutorCounters {
  std::atomic<std::int64_t> started{0}, succeeded{0}, failed{0}, canceled{0}, resumed{0};
  std::atomic<int> running{0};
};

class LocalExecutor {
 public:
  LocalExecutor(JobStore& store, ExecutorConfig config) : store_(store), config_(std::move(config)) {}
  ~LocalExecutor() { stop(); }
  LocalExecutor(const LocalExecutor&) = delete;
  LocalExecutor& operator=(const LocalExecutor&) = delete;

  void start();
  // Asks running children to stop (SIGTERM: they write a checkpoint), waits up to the grace
  // period, kills what is left, and requeues their jobs. Returns when the thread has ended.
  void stop();
  const ExecutorCounters& counters() const { return counters_; }

 private:
  struct Running {
    ChildProcess process;
    Claim claim;
    bool render = false;    // drawing the pictures of claim.job_id, not running it
    std::string last_line;  // a render's outcome (its last stdout line)
    double started_at = 0;  // steady seconds; renders only
    std::string folder, mode;
    std::string buffer;       // an incomplete stdout line
    double term_sent_at = 0;  // steady seconds; 0: not sent
    bool canceling = false;
    double last_progress_write = 0;
  };

  void loop();
  void claim_and_start();
  void start_attempt(const Claim& claim);
  bool start_render();  // false: nothing to draw
  void finish_render(Running& run, int wait_status);
  void count_running();                                            // counters_.running: engine runs, not renders
  static void report_store(const Status& s, std::int64_t job_id);  // logs a store error of the pictures path
  Status launch(Running& run, bool resume);
  void read_output(Running& run);
  void handle_line(Running& run, const std::string& line);
  void check_cancels(double now);
  void reap();
  void finish(Running& run, int wait_status);
  void shut_down_children();
  std::string prepare_folder(const Claim& claim, bool& can_resume, Status& status);

  JobStore& store_;
  ExecutorConfig config_;
  ExecutorCounters counters_;
  std::map<pid_t, Running> running_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace pdsfem::service

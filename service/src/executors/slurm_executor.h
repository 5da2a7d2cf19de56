// The Slurm executor: each run is a Slurm batch job (`pdsfem serve --executor slurm`). It submits
// FOLDER/slurm-job.sh with sbatch, watches all its jobs with one squeue call (scontrol for the exit
// code of a job that ended, sacct for one the controller has forgotten) and cancels with scancel.
// The attempt folders must be on a file system that the compute nodes share with the daemon.
//
// The batch script keeps the executor contract (executor.h) on the node:
// - a run over ranks (AttemptLaunch::ranks above 1) is one job of that many tasks, each with the
//   run's threads, and its engine is `srun --mpi=PMI MPI_ENGINE` (pdsfem-mpi): srun passes the
//   signals below on to every rank, and exits with the ranks' status;
// - it runs `ENGINE run --resume FOLDER` when the folder holds an earlier run's files (a previous
//   attempt's, or its own before Slurm requeued it) and starts afresh when the engine refuses;
// - SIGTERM (scancel, a requeue, preemption) is passed to the run, which checkpoints and exits 3;
// - with a time limit, Slurm sends SIGUSR1 `signal_lead_seconds` before it (--signal=B:USR1@LEAD):
//   the run checkpoints and stops, and the script requeues its own job (scontrol requeue), which
//   resumes from that checkpoint under the same job id. After two resumes in a row that got no
//   checkpoint past one step (a set-up that outlasts the time before the signal), a third is not
//   requeued: it exits kExitStalledAtTimeLimit and says why on stderr, and the job is not retried.
// Jobs outlive the daemon: a daemon that starts adopts its predecessor's jobs by their ids, and
// finds one whose id it never recorded by its unique name.
#pragma once

#include <optional>
#include <string>

#include "executors/executor.h"

namespace pdsfem::service {

struct SlurmConfig {
  std::string partition;          // empty: the cluster's default
  std::string account;            // empty: the user's default
  std::string time_limit;         // sbatch --time: "MINUTES", "H:MM:SS", "D-HH:MM"...; empty: none
  int signal_lead_seconds = 120;  // SIGUSR1 this long before the time limit
  std::string srun_mpi = "pmix";  // srun --mpi of a run over ranks: the cluster's PMI plugin
  double command_timeout_seconds = 60;
};

// Checks a --time-limit for sbatch (minutes, M:S, H:M:S, D-H, D-H:M, D-H:M:S); the error names the
// option and the accepted forms.
Status check_slurm_time_limit(const std::string& limit);
// Seconds of a valid time limit.
long slurm_time_limit_seconds(const std::string& limit);

class SlurmExecutor final : public Executor {
 public:
  explicit SlurmExecutor(SlurmConfig config) : config_(std::move(config)) {}
  std::string name() const override { return "slurm"; }
  bool runs_outlive_daemon() const override { return true; }
  bool start_failures_are_transient() const override { return true; }
  Result<std::string> start(const AttemptLaunch& launch) override;
  std::map<std::string, RunObservation> watch(const std::vector<WatchedRun>& runs) override;
  void cancel(const std::string& handle) override;
  void kill(const std::string& handle) override;
  Result<std::string> find(const std::string& name) override;
  bool stop_orphan(const std::string&) override { return true; }

  // The batch script of one attempt (written to FOLDER/slurm-job.sh by start).
  std::string batch_script(const AttemptLaunch& launch) const;

 private:
  // Where a job that squeue does not show as live stands: scontrol, then sacct, then the folder.
  std::optional<RunObservation> ended_job(const WatchedRun& run) const;
  SlurmConfig config_;
};

}  // namespace pdsfem::service

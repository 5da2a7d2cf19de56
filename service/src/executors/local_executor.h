// The local executor: each run is a child process of the daemon (child_process.h), in its own
// process group, dying with the daemon. A run starts with `ENGINE run --resume FOLDER` when the
// folder holds an earlier run's files (an earlier attempt's, copied in by the runner) and falls
// back to `ENGINE run FOLDER/scene.json --out FOLDER` when the engine refuses the resume (exit 2:
// no usable checkpoint); otherwise it starts afresh. Handles are "PID:START" (START: /proc/PID/stat field 22),
// so that a restarted daemon tells its predecessor's run from a process that reused the pid.
#pragma once

#include <sys/types.h>

#include <map>
#include <string>

#include "executors/child_process.h"
#include "executors/executor.h"

namespace pdsfem::service {

class LocalExecutor final : public Executor {
 public:
  // `mpirun`: the absolute path of Open MPI's mpirun, for runs of more than one rank.
  explicit LocalExecutor(std::string mpirun = {}) : mpirun_(std::move(mpirun)) {}
  std::string name() const override { return "local"; }
  bool runs_outlive_daemon() const override { return false; }
  bool start_failures_are_transient() const override { return false; }
  Result<std::string> start(const AttemptLaunch& launch) override;
  std::map<std::string, RunObservation> watch(const std::vector<WatchedRun>& runs) override;
  void cancel(const std::string& handle) override;
  void kill(const std::string& handle) override;
  Result<std::string> find(const std::string& name) override;
  bool stop_orphan(const std::string& handle) override;

 private:
  struct Child {
    ChildProcess process;
    AttemptLaunch launch;
    bool resuming = false;
    bool canceled = false;
  };
  Result<ChildProcess> spawn(const AttemptLaunch& launch, bool resume);

  std::map<std::string, Child> children_;  // by handle
  std::string mpirun_;
};

// "PID:START" of a child, and back; false when `handle` is not of that form.
std::string local_handle(const ChildProcess& child);
bool parse_local_handle(const std::string& handle, pid_t& pid, std::string& start_time);

}  // namespace pdsfem::service

// Running a short command (sbatch, squeue, scontrol, scancel, sacct) to its end and keeping what
// it printed: the Slurm executor's only way of talking to the scheduler. A command that runs past
// its timeout is killed, so a hung controller cannot stall the daemon's runner for long.
#pragma once

#include <string>
#include <vector>

#include "pdsfem/status.h"

namespace pdsfem::service {

struct CommandOutput {
  int exit_code = 0;  // negative: killed by that signal
  std::string out, err;
  bool timed_out = false;
};

// Runs argv[0] (looked up on PATH) with `argv`; stdin is /dev/null. An I/O error only when it
// cannot be started at all.
Result<CommandOutput> run_command(const std::vector<std::string>& argv, double timeout_seconds);

// "sbatch --parsable x.sh", for messages.
std::string command_text(const std::vector<std::string>& argv);

}  // namespace pdsfem::service

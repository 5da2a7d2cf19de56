// Starting and stopping one engine run as a child process. The child gets its own process group
// (so a signal reaches the run and anything it starts), dies with the thread that started it
// (PR_SET_PDEATHSIG: a daemon killed with -9 leaves no run behind to run twice), and inherits no
// descriptor of the daemon's (its sockets, the database): its stdout and stderr are appended to
// files, so what it reports survives the daemon and any executor can read it.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "pdsfem/status.h"

namespace pdsfem::service {

struct ChildProcess {
  pid_t pid = -1;          // also the process group id
  std::string start_time;  // /proc/PID/stat field 22, to recognise this child after a restart
};

// Starts `argv[0]` with `argv`; stdout and stderr are appended to the two files. Call from a
// thread that lives as long as the children should.
Result<ChildProcess> start_child(const std::vector<std::string>& argv, const std::string& stdout_path,
                                 const std::string& stderr_path);

// The start time of `pid` from /proc, empty when there is no such process.
std::string process_start_time(pid_t pid);

// Sends `signal` to the child's process group.
void signal_group(pid_t pgid, int signal);

// Kills the process group of a child left by a dead daemon, if `pid` still is that child, and
// waits up to `timeout_seconds` for it to go. Returns true when it is gone.
bool kill_orphan(pid_t pid, const std::string& start_time, double timeout_seconds);

}  // namespace pdsfem::service

// The local executor (see local_executor.h). Exit statuses follow the engine's contract: 0 done
// (result.json written), 2 bad input (or, for --resume, no usable checkpoint), 3 interrupted after
// a checkpoint, anything else a failure.
#include "executors/local_executor.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

namespace pdsfem::service {
namespace {

namespace fs = std::filesystem;

// Whether an earlier run left files here (copied from the previous attempt): then the run tries
// to resume from them, and the engine says (exit 2) when none is a checkpoint it can use.
bool holds_run_files(const std::string& folder) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    const std::string n = e.path().filename().string();
    if (n != "scene.json" && n != "progress.jsonl" && n != "stderr.log") return true;
  }
  return false;
}

}  // namespace

std::string local_handle(const ChildProcess& child) { return std::to_string(child.pid) + ":" + child.start_time; }

bool parse_local_handle(const std::string& handle, pid_t& pid, std::string& start_time) {
  const std::size_t colon = handle.find(':');
  if (colon == std::string::npos || colon == 0) return false;
  try {
    std::size_t used = 0;
    const long long p = std::stoll(handle.substr(0, colon), &used);
    if (used != colon || p <= 0) return false;
    pid = static_cast<pid_t>(p);
  } catch (const std::exception&) {
    return false;
  }
  start_time = handle.substr(colon + 1);
  return true;
}

Result<ChildProcess> LocalExecutor::spawn(const AttemptLaunch& launch, bool resume) {
  const fs::path folder(launch.folder);
  std::vector<std::string> argv = {launch.engine, "run"};
  if (launch.ranks > 1) {
    // The ranks share the machine with the daemon's other runs: no binding to cores, which two
    // runs' mpiruns would each make from core 0.
    argv = {mpirun_, "-np", std::to_string(launch.ranks), "--bind-to", "none", "--oversubscribe"};
    if (::geteuid() == 0) argv.push_back("--allow-run-as-root");
    argv.insert(argv.end(), {launch.mpi_engine, "run"});
  }
  if (resume)
    argv.insert(argv.end(), {"--resume", launch.folder});
  else
    argv.insert(argv.end(), {(folder / "scene.json").string(), "--out", launch.folder});
  argv.insert(argv.end(), {"--threads", std::to_string(launch.threads), "--progress", "json", "--defer-pictures"});
  if (!launch.cache.empty()) argv.insert(argv.end(), {"--cache", launch.cache});
  return start_child(argv, (folder / "progress.jsonl").string(), (folder / "stderr.log").string());
}

Result<std::string> LocalExecutor::start(const AttemptLaunch& launch) {
  const bool resume = holds_run_files(launch.folder);
  Result<ChildProcess> child = spawn(launch, resume);
  if (!child) return child.status();
  const std::string handle = local_handle(child.value());
  children_[handle] = Child{child.value(), launch, resume, false};
  return handle;
}

std::map<std::string, RunObservation> LocalExecutor::watch(const std::vector<WatchedRun>& runs) {
  std::map<std::string, RunObservation> out;
  for (const WatchedRun& w : runs) {
    auto it = children_.find(w.handle);
    if (it == children_.end()) {
      // Not a child of this daemon (a handle of a dead one): nothing runs it any more.
      out[w.handle] = {RunObservation::Phase::kEnded, "GONE", RunEndKind::kLost, -1, "the run's process is gone", ""};
      continue;
    }
    Child& c = it->second;
    int status = 0;
    if (::waitpid(c.process.pid, &status, WNOHANG) != c.process.pid) {
      out[w.handle] = {RunObservation::Phase::kRunning, "RUNNING", RunEndKind::kExited, 0, "", ""};
      continue;
    }
    const bool exited = WIFEXITED(status);
    const int code = exited ? WEXITSTATUS(status) : -WTERMSIG(status);
    if (c.resuming && exited && code == 2 && !c.canceled) {
      // No usable checkpoint after all: the same attempt starts afresh, under the new child's handle.
      Result<ChildProcess> fresh = spawn(c.launch, false);
      if (fresh) {
        Child restarted{fresh.value(), c.launch, false, false};
        const std::string handle = local_handle(restarted.process);
        children_.erase(it);
        children_[handle] = restarted;
        RunObservation o{RunObservation::Phase::kRunning, "RUNNING", RunEndKind::kExited, 0, "", ""};
        o.new_handle = handle;
        out[w.handle] = o;
        continue;
      }
      out[w.handle] = {RunObservation::Phase::kEnded,
                       "EXITED",
                       RunEndKind::kExited,
                       -1,
                       "cannot start afresh after a refused resume: " + fresh.status().message(),
                       ""};
      children_.erase(it);
      continue;
    }
    RunObservation o{RunObservation::Phase::kEnded,
                     exited ? "EXITED" : "KILLED",
                     RunEndKind::kExited,
                     code,
                     exited ? "exit status " + std::to_string(code) : "killed by signal " + std::to_string(-code),
                     ""};
    if (c.canceled && !(exited && code == 0)) o.end = RunEndKind::kCanceled;
    out[w.handle] = o;
    children_.erase(it);
  }
  return out;
}

void LocalExecutor::cancel(const std::string& handle) {
  auto it = children_.find(handle);
  if (it == children_.end()) return;
  it->second.canceled = true;
  // mpirun passes SIGUSR1 on to the ranks, which checkpoint and exit 3; on SIGTERM it would kill
  // them itself and exit 1.
  signal_group(it->second.process.pid, it->second.launch.ranks > 1 ? SIGUSR1 : SIGTERM);
}

void LocalExecutor::kill(const std::string& handle) {
  auto it = children_.find(handle);
  if (it != children_.end()) signal_group(it->second.process.pid, SIGKILL);
}

Result<std::string> LocalExecutor::find(const std::string&) {
  // A child whose handle was never recorded died with its daemon (PR_SET_PDEATHSIG).
  return std::string();
}

bool LocalExecutor::stop_orphan(const std::string& handle) {
  pid_t pid = 0;
  std::string start;
  if (!parse_local_handle(handle, pid, start)) return true;  // nothing this executor could have started
  return kill_orphan(pid, start, 10);
}

}  // namespace pdsfem::service

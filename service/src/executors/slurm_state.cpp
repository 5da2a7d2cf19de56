#include "executors/slurm_state.h"

#include <array>
#include <cstdlib>

namespace pdsfem::service {
namespace {

std::string base_state(const std::string& state) {
  const std::size_t space = state.find(' ');
  std::string s = space == std::string::npos ? state : state.substr(0, space);
  if (!s.empty() && s.back() == '+') s.pop_back();  // sacct marks truncated names with '+'
  return s;
}

// "CODE:SIGNAL" -> the exit code, or minus the signal that killed it; 0 when empty.
int exit_status_of(const std::string& exit_code) {
  if (exit_code.empty()) return 0;
  const std::size_t colon = exit_code.find(':');
  const int code = std::atoi(exit_code.substr(0, colon).c_str());
  const int signal = colon == std::string::npos ? 0 : std::atoi(exit_code.substr(colon + 1).c_str());
  return signal > 0 ? -signal : code;
}

bool in(const std::string& s, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (s == n) return true;
  return false;
}

}  // namespace

bool is_final_slurm_state(const std::string& state) {
  return in(base_state(state), {"COMPLETED", "FAILED", "SPECIAL_EXIT", "CANCELLED", "TIMEOUT", "DEADLINE",
                                "OUT_OF_MEMORY", "PREEMPTED", "NODE_FAIL", "BOOT_FAIL", "REVOKED"});
}

RunObservation slurm_observation(const std::string& state, const std::string& exit_code) {
  const std::string s = base_state(state);
  RunObservation o;
  o.executor_state = s;
  if (in(s, {"RUNNING", "COMPLETING", "SIGNALING", "STAGE_OUT", "RESIZING"})) {
    o.phase = RunObservation::Phase::kRunning;
    return o;
  }
  if (!is_final_slurm_state(s)) return o;  // waiting, or a state this table does not know yet
  o.phase = RunObservation::Phase::kEnded;
  o.exit_code = exit_status_of(exit_code);
  const std::string code = exit_code.empty() ? "" : " (exit code " + exit_code + ")";
  if (in(s, {"COMPLETED", "FAILED", "SPECIAL_EXIT"})) {
    o.end = RunEndKind::kExited;
    if (s != "COMPLETED" && o.exit_code == 0) o.exit_code = 1;  // failed, whatever the record lacks
    o.detail = "Slurm state " + s + code;
  } else if (s == "CANCELLED") {
    o.end = RunEndKind::kCanceled;
    o.detail = "Slurm state CANCELLED" + code;
  } else if (in(s, {"TIMEOUT", "DEADLINE"})) {
    o.end = RunEndKind::kTimeLimit;
    o.detail = "Slurm state " + s + ": the time limit came before the run could checkpoint and be requeued";
  } else if (s == "OUT_OF_MEMORY") {
    o.end = RunEndKind::kOutOfMemory;
    o.detail = "Slurm state OUT_OF_MEMORY: the run needed more memory than the job was given";
  } else {
    o.end = RunEndKind::kLost;
    o.detail = "Slurm state " + s + ": the run was lost, not failed; it resumes from its checkpoint";
  }
  return o;
}

RunObservation requeue_aware(const RunObservation& seen, const std::string& newest_line, double age_seconds,
                             double grace_seconds) {
  if (seen.phase != RunObservation::Phase::kEnded || seen.executor_state == "COMPLETED") return seen;
  if (newest_line.find("\"event\":\"requeue\"") == std::string::npos || age_seconds > grace_seconds) return seen;
  RunObservation waiting;
  waiting.executor_state = "REQUEUING";
  return waiting;
}

}  // namespace pdsfem::service

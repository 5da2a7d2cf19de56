// Job states, named as in GA4GH WES where they fit (DESIGN.md "Service decisions"), and the
// states of one attempt (one child process).
#pragma once

#include <array>
#include <string>

namespace pdsfem::service {

// QUEUED -> INITIALIZING (claimed, folder being prepared) -> RUNNING (child started) ->
// COMPLETE | EXECUTOR_ERROR (the run failed for good) | SYSTEM_ERROR (the service failed);
// a cancel moves QUEUED to CANCELED at once and a started job through CANCELING to CANCELED.
inline constexpr std::array<const char*, 8> kJobStates = {"QUEUED",         "INITIALIZING", "RUNNING",   "COMPLETE",
                                                          "EXECUTOR_ERROR", "SYSTEM_ERROR", "CANCELING", "CANCELED"};

inline bool is_job_state(const std::string& s) {
  for (const char* state : kJobStates) {
    if (s == state) return true;
  }
  return false;
}

inline bool is_terminal_state(const std::string& s) {
  return s == "COMPLETE" || s == "EXECUTOR_ERROR" || s == "SYSTEM_ERROR" || s == "CANCELED";
}

// The states whose job a new submission of the same point runs again (JobStore's
// insert_or_reuse_job requeues them); a job in any other state is reused as it is.
inline bool resubmission_runs_again(const std::string& s) {
  return s == "CANCELED" || s == "EXECUTOR_ERROR" || s == "SYSTEM_ERROR" || s == "CANCELING";
}

// How one attempt ended, as the executor saw it.
enum class AttemptEnd {
  kSucceeded,     // exit 0 and a readable result.json
  kFailed,        // the run failed; retried while attempts remain
  kNotRetryable,  // retrying as it is cannot help: exit 2 on a fresh start, a run stalled at its time limit
  kCanceled,      // stopped because a cancel was requested
  kInterrupted,   // stopped because the daemon is shutting down: requeued, not counted
  kSystemError,   // the service could not start or watch the run
};

}  // namespace pdsfem::service

// Slurm's job states (squeue %T, scontrol JobState, sacct State) in the executor's terms
// (executor.h). Pure functions, so that the whole table is tested without a cluster.
#pragma once

#include <string>

#include "executors/executor.h"

namespace pdsfem::service {

// `state` as Slurm prints it ("CANCELLED by 0" is CANCELLED); `exit_code` as "CODE:SIGNAL"
// (scontrol's ExitCode, sacct's ExitCode), empty when not known. Waiting: PENDING, CONFIGURING,
// REQUEUED, REQUEUE_FED, REQUEUE_HOLD, RESV_DEL_HOLD, SUSPENDED, STOPPED and any state this table
// does not know (watched again later). Running: RUNNING, COMPLETING, SIGNALING, STAGE_OUT,
// RESIZING. Ended: COMPLETED, FAILED and SPECIAL_EXIT (exited), CANCELLED (canceled), TIMEOUT
// and DEADLINE (time limit), OUT_OF_MEMORY, and PREEMPTED, NODE_FAIL, BOOT_FAIL, REVOKED (lost:
// not the run's fault).
RunObservation slurm_observation(const std::string& state, const std::string& exit_code);

// Whether a state is one a job leaves no more (its record then carries the exit code).
bool is_final_slurm_state(const std::string& state);

// What the executor makes of a job seen in a final state other than COMPLETED while its batch
// script has announced a self-requeue at the time limit ({"event":"requeue"} the newest line of
// progress.jsonl, written `age_seconds` ago). `scontrol requeue` ends the script with SIGTERM, and
// the controller can show that end (FAILED, exit 143) for a moment before it shows the job pending
// again: read as a failure, it would start a second attempt beside the requeued job. So for
// `grace_seconds` after the announcement such an end is "waiting" (executor state REQUEUING); a
// requeue that never happens is an end again once the grace is over.
RunObservation requeue_aware(const RunObservation& seen, const std::string& newest_line, double age_seconds,
                             double grace_seconds);

}  // namespace pdsfem::service

// Slurm's job states in the executor's terms, the whole table (executors/slurm_state.h), and the
// --time-limit forms sbatch accepts.
#include "executors/slurm_state.h"

#include <gtest/gtest.h>

#include "executors/slurm_executor.h"

namespace pdsfem::service {
namespace {

using Phase = RunObservation::Phase;

TEST(SlurmState, WaitingAndRunningStatesAreNotEnds) {
  for (const char* s : {"PENDING", "CONFIGURING", "REQUEUED", "REQUEUE_FED", "REQUEUE_HOLD", "RESV_DEL_HOLD",
                        "SUSPENDED", "STOPPED", "SOME_NEW_STATE"}) {
    EXPECT_EQ(slurm_observation(s, "").phase, Phase::kWaiting) << s;
    EXPECT_FALSE(is_final_slurm_state(s)) << s;
  }
  for (const char* s : {"RUNNING", "COMPLETING", "SIGNALING", "STAGE_OUT", "RESIZING"})
    EXPECT_EQ(slurm_observation(s, "").phase, Phase::kRunning) << s;
}

TEST(SlurmState, AnEndJustAfterAnAnnouncedSelfRequeueIsWaitingUntilTheGraceRunsOut) {
  const std::string requeue = R"({"event":"requeue","reason":"time limit"})";
  const std::string progress = R"({"event":"progress","step":10,"fraction":0.5})";
  const RunObservation failed = slurm_observation("FAILED", "0:15");  // scontrol requeue's SIGTERM
  RunObservation o = requeue_aware(failed, requeue, 3, 120);
  EXPECT_EQ(o.phase, Phase::kWaiting);
  EXPECT_EQ(o.executor_state, "REQUEUING");
  EXPECT_EQ(requeue_aware(slurm_observation("CANCELLED", "0:15"), requeue, 3, 120).phase, Phase::kWaiting);
  // The grace is over, the newest line is the run's own, or the job completed: the end stands.
  EXPECT_EQ(requeue_aware(failed, requeue, 121, 120).phase, Phase::kEnded);
  EXPECT_EQ(requeue_aware(failed, progress, 3, 120).phase, Phase::kEnded);
  EXPECT_EQ(requeue_aware(failed, "", 0, 120).phase, Phase::kEnded);
  const RunObservation done = slurm_observation("COMPLETED", "0:0");
  EXPECT_EQ(requeue_aware(done, requeue, 3, 120).phase, Phase::kEnded);
  // Waiting and running observations pass through.
  EXPECT_EQ(requeue_aware(slurm_observation("RUNNING", ""), requeue, 3, 120).phase, Phase::kRunning);
}

TEST(SlurmState, EachEndStateMapsToItsKindWithTheExitCode) {
  struct Case {
    const char* state;
    const char* exit_code;
    RunEndKind kind;
    int exit_status;
  };
  for (const Case& c :
       {Case{"COMPLETED", "0:0", RunEndKind::kExited, 0}, Case{"FAILED", "3:0", RunEndKind::kExited, 3},
        Case{"FAILED", "0:9", RunEndKind::kExited, -9}, Case{"FAILED", "", RunEndKind::kExited, 1},
        Case{"SPECIAL_EXIT", "1:0", RunEndKind::kExited, 1}, Case{"CANCELLED by 0", "0:15", RunEndKind::kCanceled, -15},
        Case{"CANCELLED", "3:0", RunEndKind::kCanceled, 3}, Case{"TIMEOUT", "0:1", RunEndKind::kTimeLimit, -1},
        Case{"DEADLINE", "", RunEndKind::kTimeLimit, 0}, Case{"OUT_OF_MEMORY", "0:125", RunEndKind::kOutOfMemory, -125},
        Case{"PREEMPTED", "0:15", RunEndKind::kLost, -15}, Case{"NODE_FAIL", "", RunEndKind::kLost, 0},
        Case{"BOOT_FAIL", "", RunEndKind::kLost, 0}, Case{"REVOKED", "", RunEndKind::kLost, 0},
        Case{"NODE_FAIL+", "", RunEndKind::kLost, 0}}) {
    RunObservation o = slurm_observation(c.state, c.exit_code);
    EXPECT_EQ(o.phase, Phase::kEnded) << c.state;
    EXPECT_EQ(o.end, c.kind) << c.state;
    EXPECT_EQ(o.exit_code, c.exit_status) << c.state << " " << c.exit_code;
    EXPECT_TRUE(is_final_slurm_state(c.state)) << c.state;
    EXPECT_FALSE(o.detail.empty()) << c.state;
    EXPECT_EQ(o.executor_state.find(' '), std::string::npos) << o.executor_state;
  }
}

TEST(SlurmState, TimeLimitsInEverySbatchFormAndClearErrorsOtherwise) {
  struct Case {
    const char* limit;
    long seconds;
  };
  for (const Case& c : {Case{"90", 5400}, Case{"2:30", 150}, Case{"1:00:00", 3600}, Case{"2-3", 2 * 86400 + 3 * 3600},
                        Case{"1-0:30", 86400 + 1800}, Case{"1-2:3:4", 86400 + 7200 + 180 + 4}}) {
    EXPECT_TRUE(check_slurm_time_limit(c.limit)) << c.limit;
    EXPECT_EQ(slurm_time_limit_seconds(c.limit), c.seconds) << c.limit;
  }
  for (const char* bad : {"1h", "-5", "1:2:3:4", "1-", "ten", "1:", " 5"}) {
    Status s = check_slurm_time_limit(bad);
    EXPECT_FALSE(s) << bad;
    EXPECT_NE(s.to_string().find("--time-limit"), std::string::npos) << s.to_string();
  }
}

}  // namespace
}  // namespace pdsfem::service

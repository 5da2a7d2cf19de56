// The Slurm batch script (SlurmExecutor::batch_script) run by bash without Slurm: a stand-in engine
// that checkpoints step 1 and then waits for SIGTERM (a run whose set-up outlasts the time before
// the limit's signal), and a stand-in `scontrol` that records its calls. Each start of the script
// is one start of the Slurm job, and SIGUSR1 is the limit's signal. Where tests/slurm needs a
// whole Slurm, this runs everywhere in seconds.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "executors/slurm_executor.h"

namespace pdsfem::service {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class SlurmScript : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pdsfem-slurm-script-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "attempt");
    fs::create_directories(dir_ / "bin");
    std::ofstream(dir_ / "attempt" / "scene.json") << "{}\n";
    write_engine(1);
    write_executable(dir_ / "bin" / "scontrol",
                     "#!/bin/bash\necho \"$*\" >> \"" + (dir_ / "scontrol.log").string() + "\"\n");
    write_script(1);
  }
  // The batch script of a run over `ranks` ranks (1: threaded); over ranks its engine is
  // bin/engine-mpi, a copy of the stand-in engine.
  void write_script(int ranks, const std::string& cache = "") {
    SlurmConfig config;
    config.time_limit = "1";
    SlurmExecutor slurm(config);
    AttemptLaunch launch;
    launch.folder = (dir_ / "attempt").string();
    launch.engine = (dir_ / "bin" / "engine").string();
    launch.name = "pdsfem-a1";
    launch.threads = 3;
    launch.ranks = ranks;
    launch.mpi_engine = (dir_ / "bin" / "engine-mpi").string();
    launch.cache = cache;
    std::ofstream(dir_ / "attempt" / "slurm-job.sh") << slurm.batch_script(launch);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `ENGINE run SCENE --out DIR ...` or `ENGINE run --resume DIR ...`: a checkpoint at STEP (a
  // file, so that the next start resumes), then nothing until SIGTERM, then the checkpoint again
  // and exit 3, as `pdsfem run` does when stopped.
  void write_engine(int step) {
    const std::string text = R"sh(#!/bin/bash
if [ "$2" = --resume ]; then folder=$3; else folder=$4; fi
printf '[%s]\n' "$@" >> "$folder/engine-args.log"
trap 'echo "{\"event\":\"checkpoint\",\"path\":\"$folder/ckpt-STEP.h5\",\"step\":STEP}"; exit 3' TERM
touch "$folder/ckpt-STEP.h5"
echo "{\"event\":\"checkpoint\",\"path\":\"$folder/ckpt-STEP.h5\",\"step\":STEP}"
while :; do sleep 0.02; done
)sh";
    const std::string engine = std::regex_replace(text, std::regex("STEP"), std::to_string(step));
    write_executable(dir_ / "bin" / "engine", engine);
    write_executable(dir_ / "bin" / "engine-mpi", engine);
  }
  static void write_executable(const fs::path& p, const std::string& text) {
    std::ofstream(p) << text;
    fs::permissions(p, fs::perms::owner_all);
  }

  // One start of the job: the script's output appended to progress.jsonl and stderr.log (as
  // sbatch --open-mode=append does), SIGUSR1 once the engine has announced a checkpoint in this
  // start; the script's exit status.
  int start_and_signal() {
    const fs::path a = dir_ / "attempt";
    const std::string driver =
        "cd '" + a.string() + "' && export PATH='" + (dir_ / "bin").string() +
        "':\"$PATH\" SLURM_JOB_ID=7 && before=$(grep -c checkpoint progress.jsonl 2>/dev/null)"
        " ; bash slurm-job.sh >> progress.jsonl 2>> stderr.log & p=$! ; "
        "for i in $(seq 500); do [ \"$(grep -c checkpoint progress.jsonl)\" -gt \"${before:-0}\" ]"
        " && break; sleep 0.01; done; kill -USR1 $p; wait $p; exit $?";
    const int status = std::system(("bash -c \"" + escaped(driver) + "\"").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  static std::string escaped(const std::string& s) {
    std::string out;
    for (char c : s) {
      if (c == '"' || c == '\\' || c == '$' || c == '`') out += '\\';
      out += c;
    }
    return out;
  }

  fs::path dir_;
};

TEST_F(SlurmScript, IsValidBash) {
  const std::string cmd = "bash -n '" + (dir_ / "attempt" / "slurm-job.sh").string() + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
}

// The first start gets to step 1 and is requeued; two resumes that get no further are requeued
// too (Slurm may signal a minute early: one unlucky window proves nothing); the third is refused
// with exit status kExitStalledAtTimeLimit and a reason on stderr, and scontrol is not called.
TEST_F(SlurmScript, ResumesThatNeverGetPastOneStepAreRequeuedTwiceThenRefused) {
  for (int start = 1; start <= 3; ++start) {
    EXPECT_EQ(start_and_signal(), 3) << "start " << start << ": " << read(dir_ / "attempt" / "stderr.log");
    EXPECT_EQ(count(read(dir_ / "scontrol.log"), "requeue 7"), start) << "start " << start;
  }
  EXPECT_EQ(start_and_signal(), kExitStalledAtTimeLimit);
  EXPECT_EQ(count(read(dir_ / "scontrol.log"), "requeue 7"), 3);
  const std::string progress = read(dir_ / "attempt" / "progress.jsonl");
  EXPECT_EQ(count(progress, R"({"event":"requeue","reason":"time limit","step":1})"), 3) << progress;
  const std::string err = read(dir_ / "attempt" / "stderr.log");
  EXPECT_NE(err.find("three resumes in a row were stopped by the time limit's signal before they got past step 1"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("not requeued"), std::string::npos) << err;
}

// The daemon's set-up cache reaches the engine as `--cache DIR`, a path with a space in it one
// argument (the stand-in engine logs each argument in brackets);
// without one the engine gets no --cache.
TEST_F(SlurmScript, PassesTheSetUpCacheToTheEngineWhenItHasOne) {
  EXPECT_EQ(start_and_signal(), 3) << read(dir_ / "attempt" / "stderr.log");
  EXPECT_EQ(count(read(dir_ / "attempt" / "engine-args.log"), "--cache"), 0);
  const std::string cache = (dir_ / "the cache").string();
  write_script(1, cache);
  EXPECT_EQ(start_and_signal(), 3) << read(dir_ / "attempt" / "stderr.log");
  const std::string args = read(dir_ / "attempt" / "engine-args.log");
  EXPECT_EQ(count(args, "[--defer-pictures]\n[--cache]\n[" + cache + "]\n"), 1) << args;
}

// A run over ranks is one srun of pdsfem-mpi with a task a rank and the run's threads a task (a
// stand-in srun records its options and becomes the command, as srun's signal passing makes it
// for the script); the limit's signal stops it through srun and requeues it as a threaded run.
TEST_F(SlurmScript, ARunOverRanksIsOneSrunOfTheMpiEngineAndIsRequeuedThroughIt) {
  write_script(2);
  write_executable(dir_ / "bin" / "srun", "#!/bin/bash\necho \"$*\" >> \"" + (dir_ / "srun.log").string() +
                                              "\"\nwhile [ \"${1#--}\" != \"$1\" ]; do shift; done\nexec \"$@\"\n");
  const std::string script = read(dir_ / "attempt" / "slurm-job.sh");
  EXPECT_EQ(count(script, "#SBATCH --ntasks=2\n"), 1) << script;
  EXPECT_EQ(count(script, "#SBATCH --cpus-per-task=3\n"), 1) << script;
  EXPECT_EQ(start_and_signal(), 3) << read(dir_ / "attempt" / "stderr.log");
  EXPECT_EQ(count(read(dir_ / "scontrol.log"), "requeue 7"), 1);
  const std::string srun = read(dir_ / "srun.log");
  EXPECT_EQ(count(srun, "--mpi=pmix --ntasks=2 --cpus-per-task=3 " + (dir_ / "bin" / "engine-mpi").string() + " run " +
                            (dir_ / "attempt" / "scene.json").string()),
            1)
      << srun;
  EXPECT_EQ(count(srun, "--threads 3 --progress json"), 1) << srun;
  // The requeued start resumes, through srun again.
  EXPECT_EQ(start_and_signal(), 3) << read(dir_ / "attempt" / "stderr.log");
  EXPECT_EQ(count(read(dir_ / "srun.log"), "engine-mpi run --resume " + (dir_ / "attempt").string()), 1)
      << read(dir_ / "srun.log");
}

// A threaded run starts the engine itself, with no srun.
TEST_F(SlurmScript, AThreadedRunIsNoSrunStep) {
  const std::string script = read(dir_ / "attempt" / "slurm-job.sh");
  EXPECT_EQ(count(script, "#SBATCH --ntasks=1\n"), 1) << script;
  EXPECT_EQ(count(script, "launch=()\n"), 1) << script;
  EXPECT_EQ(count(script, "srun"), 0) << script;
}

// A resume that gets past the step it resumed from is requeued, however many came before.
TEST_F(SlurmScript, AResumeThatAdvancesIsRequeuedAgain) {
  for (int start = 1; start <= 3; ++start) EXPECT_EQ(start_and_signal(), 3) << "start " << start;
  write_engine(2);  // the next start checkpoints step 2 before the signal
  EXPECT_EQ(start_and_signal(), 3) << read(dir_ / "attempt" / "stderr.log");
  EXPECT_EQ(count(read(dir_ / "scontrol.log"), "requeue 7"), 4);
  EXPECT_NE(read(dir_ / "attempt" / "progress.jsonl").find(R"({"event":"requeue","reason":"time limit","step":2})"),
            std::string::npos);
}

}  // namespace
}  // namespace pdsfem::service

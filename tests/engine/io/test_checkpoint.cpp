// Checkpoints: the file round-trips every State field; truncation and changed bytes anywhere are
// caught; resume picks the newest good checkpoint; and a run stopped by SIGTERM or SIGKILL, a writer
// killed at each stage of a write, or a full disk, all resume in a fresh process (with another
// thread count) to the uninterrupted run's state_hash, result and histories. The process tests
// drive the real `pdsfem` binary (PDSFEM_BINARY) as child processes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "engine/parallel_paths.h"
#include "io/checkpoint.h"
#include "pdsfem/simulation.h"
#include "pdsfem/version.h"

namespace pdsfem {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A 40 x 30 x 30 um plate at 2 um spacing with fracture on: a few thousand nodes, seconds a run.
Scene small_scene() {
  Scene s;
  s.name = "checkpoint";
  s.plate.size = {40e-6, 30e-6, 30e-6};
  s.mesh.fine_spacing = 2e-6;
  s.mesh.coarse_spacing = 6e-6;
  s.mesh.fine_radius = 10e-6;
  s.fracture.enabled = true;
  s.time.end_time = 20e-9;
  s.output.checkpoint_interval = 0;  // the tests checkpoint by step (--checkpoint-every-steps)
  s.output.pictures = false;         // rendering is tested in tests/engine/analysis
  s.output.keep_checkpoints = 3;
  return s;
}

constexpr int kEvery = 20;  // steps between checkpoints in the process tests

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

std::string fresh_dir(const std::string& name) {
  fs::path p = fs::path(::testing::TempDir()) / ("pdsfem_ckpt_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

// ---- child processes of the real binary -----------------------------------------------------

struct Child {
  int exit_code = -1;  // 128 + signal when killed
  std::vector<json> lines;
  std::string err;
};

// Runs `pdsfem ARGS --progress json`; on_line sees each JSON line of stdout with the child's pid.
Child run_pdsfem(std::vector<std::string> args, const std::function<void(const json&, pid_t)>& on_line = {},
                 const std::vector<std::pair<std::string, std::string>>& env = {},
                 const std::function<void()>& in_child = {}) {
  args.insert(args.begin(), {PDSFEM_BINARY, "run"});
  args.insert(args.end(), {"--progress", "json"});
  const std::string err_path = fresh_dir("stderr") + "/err.txt";
  int out[2];
  if (::pipe(out) != 0) return {};
  pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    int e = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(e, STDERR_FILENO);
    ::close(out[0]);
    for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
    if (in_child) in_child();
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(out[1]);
  Child c;
  FILE* f = ::fdopen(out[0], "r");
  char* line = nullptr;
  std::size_t cap = 0;
  while (::getline(&line, &cap, f) > 0) {
    json j = json::parse(line, nullptr, false);
    if (j.is_discarded()) continue;
    c.lines.push_back(j);
    if (on_line) on_line(j, pid);
  }
  std::free(line);
  std::fclose(f);
  int status = 0;
  ::waitpid(pid, &status, 0);
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  c.err = read_text(err_path);
  return c;
}

std::string scene_file(const std::string& dir, const Scene& scene) {
  const std::string path = dir + "/input.json";
  write_text(path, scene_to_json(scene).dump());
  return path;
}

Child run_fresh(const std::string& dir, const std::function<void(const json&, pid_t)>& on_line = {},
                const std::vector<std::pair<std::string, std::string>>& env = {}, int threads = 1,
                const Scene& scene = small_scene()) {
  return run_pdsfem({scene_file(dir, scene), "--out", dir, "--threads", std::to_string(threads),
                     "--checkpoint-every-steps", std::to_string(kEvery)},
                    on_line, env);
}

Child resume(const std::string& dir, int threads = 2, const std::function<void()>& in_child = {}) {
  return run_pdsfem(
      {"--resume", dir, "--threads", std::to_string(threads), "--checkpoint-every-steps", std::to_string(kEvery)}, {},
      {}, in_child);
}

std::vector<json> events(const Child& c, const std::string& name) {
  std::vector<json> out;
  for (const json& j : c.lines)
    if (j.value("event", "") == name) out.push_back(j);
  return out;
}

// The result without the fields that measure the machine rather than the run.
json comparable(json r) {
  for (const char* k : {"wall_time", "setup_time", "threads", "node_steps_per_second", "stage_seconds"}) r.erase(k);
  if (r.contains("pictures")) r["pictures"].erase("seconds");
  return r;
}

// The uninterrupted run, once for all tests (one thread).
const std::string& reference_dir() {
  static const std::string dir = [] {
    std::string d = fresh_dir("reference");
    Child c = run_fresh(d);
    EXPECT_EQ(c.exit_code, 0) << c.err;
    return d;
  }();
  return dir;
}

void expect_same_run(const std::string& dir, const std::string& ref = reference_dir()) {
  json a = json::parse(read_text(ref + "/result.json"), nullptr, false);
  json b = json::parse(read_text(dir + "/result.json"), nullptr, false);
  ASSERT_FALSE(b.is_discarded()) << "no result.json in " << dir;
  EXPECT_EQ(a["state_hash"], b["state_hash"]);
  EXPECT_TRUE(comparable(a) == comparable(b)) << json::diff(comparable(a), comparable(b)).dump();
  EXPECT_EQ(read_text(ref + "/force.csv"), read_text(dir + "/force.csv"));
  EXPECT_EQ(read_text(ref + "/energy.csv"), read_text(dir + "/energy.csv"));
}

std::int64_t total_steps() {
  return json::parse(read_text(reference_dir() + "/result.json"))["steps"].get<std::int64_t>();
}

// ---- the file itself ------------------------------------------------------------------------

// A state with a distinct value in every field, and meta to go with it.
sim::State sample_state(std::int64_t nodes, std::int64_t edges) {
  sim::State s;
  for (std::int64_t i = 0; i < 3 * nodes; ++i)
    s.u.push_back(1e-9 * i), s.v.push_back(-0.5 * i), s.f.push_back(3.25 * i);
  s.forces_valid = true;
  s.sphere = {{1e-6, 2e-6, 3e-6}, {4, -5, 6}};
  s.step = 123;
  s.time = 1.23e-8;
  for (std::int64_t e = 0; e < edges; ++e) s.broken.push_back(e % 7 == 0 ? 1 : 0);
  s.break_step = {3, 3, 50};
  s.break_edge = {0, 7, 14};
  s.break_loss = 4e-12;
  s.broken_count = 17;
  s.broken_area = 2.5e-12;
  s.last_break_time = 1.1e-8;
  s.initial_energy = 1e-9, s.fracture_energy = 2e-10, s.contact_loss = 3e-11;
  for (int i = 0; i < 123; ++i) s.force_history.push_back(0.01 * i);
  s.first_contact_time = 1e-10, s.last_contact_time = 1.2e-8, s.separation_time = -1;
  for (int i = 0; i < 5; ++i)
    s.energy_history.push_back({i * 1e-9, 1.0 * i, 2.0 * i, 3.0 * i, 4.0 * i, 5.0 * i, 6.0 * i, 7.0 * i});
  s.next_sample_time = 5.5e-9;
  for (std::int64_t i = 0; i < 3 * nodes; ++i)
    s.damping_force.push_back(-2e-3 * i), s.damping_work.push_back(-7e-15 * i);
  return s;
}

io::CheckpointMeta sample_meta(std::int64_t nodes, std::int64_t edges) {
  io::CheckpointMeta m;
  m.engine_version = engine_version();
  m.scene_json = canonical_scene_text(small_scene());
  m.dt = 1.5e-10;
  m.mesh = {nodes, 40, edges, {1, 2, 3, 4}};
  m.grad.tets = {3, 9};
  m.grad.grad = {{{1, 2, 3, 4, 5, 6, 7, 8, 9}, 10}, {{-1, -2, -3, -4, -5, -6, -7, -8, -9}, 1e-18}};
  // Not in the engine's order: a stage is read back by its name, wherever it was written.
  m.wall = {12.5, {{"output", 6}, {"fracture", 4}, {"forces", 1}, {"observe", 5}, {"integrate", 2}, {"contact", 3}}};
  return m;
}

template <typename T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

TEST(CheckpointFile, StateLayoutIsCoveredByTheCheckpoint) {
  // A new State field must be written and read by io/checkpoint.cpp (and this size updated).
  EXPECT_EQ(sizeof(sim::State), 400u) << "State changed: add the new field to the checkpoint";
}

TEST(CheckpointFile, EveryStateFieldRoundTripsBitForBit) {
  const std::string dir = fresh_dir("roundtrip");
  const sim::State s = sample_state(10, 30);
  const io::CheckpointMeta m = sample_meta(10, 30);
  ASSERT_TRUE(io::write_checkpoint_file(dir + "/c.h5", m, s));
  EXPECT_FALSE(fs::exists(dir + "/c.h5.tmp"));
  Result<io::Checkpoint> r = io::read_checkpoint_file(dir + "/c.h5");
  ASSERT_TRUE(r) << r.status().to_string();
  const sim::State& t = r->state;
  EXPECT_TRUE(same_bits(s.u, t.u) && same_bits(s.v, t.v) && same_bits(s.f, t.f));
  EXPECT_TRUE(same_bits(s.damping_force, t.damping_force) && same_bits(s.damping_work, t.damping_work));
  EXPECT_TRUE(same_bits(s.broken, t.broken));
  EXPECT_TRUE(same_bits(s.break_step, t.break_step) && same_bits(s.break_edge, t.break_edge));
  EXPECT_TRUE(same_bits(s.force_history, t.force_history));
  ASSERT_EQ(s.energy_history.size(), t.energy_history.size());
  EXPECT_EQ(std::memcmp(s.energy_history.data(), t.energy_history.data(),
                        s.energy_history.size() * sizeof(sim::EnergySample)),
            0);
  EXPECT_EQ(s.sphere.position, t.sphere.position);
  EXPECT_EQ(s.sphere.velocity, t.sphere.velocity);
  EXPECT_EQ(s.forces_valid, t.forces_valid);
  EXPECT_EQ(s.step, t.step);
  for (auto field : {&sim::State::time, &sim::State::broken_area, &sim::State::last_break_time,
                     &sim::State::initial_energy, &sim::State::fracture_energy, &sim::State::break_loss,
                     &sim::State::contact_loss, &sim::State::first_contact_time, &sim::State::last_contact_time,
                     &sim::State::separation_time, &sim::State::next_sample_time})
    EXPECT_EQ(s.*field, t.*field);
  EXPECT_EQ(s.broken_count, t.broken_count);
  EXPECT_EQ(r->meta.scene_json, m.scene_json);
  EXPECT_EQ(r->meta.engine_version, m.engine_version);
  EXPECT_EQ(r->meta.dt, m.dt);
  EXPECT_TRUE(r->meta.mesh == m.mesh);
  EXPECT_EQ(r->meta.grad.tets, m.grad.tets);
  EXPECT_EQ(std::memcmp(r->meta.grad.grad.data(), m.grad.grad.data(), 2 * sizeof(model::TetGradient)), 0);
  EXPECT_EQ(r->meta.wall.run_seconds, 12.5);
  std::map<std::string, double> written(m.wall.stage_seconds.begin(), m.wall.stage_seconds.end());
  std::map<std::string, double> read(r->meta.wall.stage_seconds.begin(), r->meta.wall.stage_seconds.end());
  EXPECT_EQ(read, written);
}

TEST(CheckpointFile, UnknownFormatVersionIsAClearError) {
  const std::string dir = fresh_dir("version");
  io::CheckpointMeta m = sample_meta(4, 5);
  m.format_version = io::kCheckpointFormatVersion + 1;
  ASSERT_TRUE(io::write_checkpoint_file(dir + "/c.h5", m, sample_state(4, 5)));
  Result<io::Checkpoint> r = io::read_checkpoint_file(dir + "/c.h5");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.status().code(), ErrorCode::kUnsupported);
  EXPECT_NE(r.status().message().find("format version " + std::to_string(m.format_version)), std::string::npos)
      << r.status().message();
}

// A real checkpoint of the small scene after a few steps.
std::string real_checkpoint(const std::string& dir) {
  auto sim = Simulation::create(small_scene(), {});
  EXPECT_TRUE(sim) << sim.status().to_string();
  for (int i = 0; i < 30; ++i) (*sim)->step();
  EXPECT_TRUE((*sim)->write_checkpoint(dir));
  return dir + "/" + io::checkpoint_file_name(30);
}

TEST(CheckpointFaults, TruncationAtAnyOffsetIsDetected) {
  const std::string dir = fresh_dir("truncate");
  const std::string good = read_text(real_checkpoint(dir));
  ASSERT_TRUE(io::read_checkpoint_file(dir + "/ckpt-30.h5"));
  std::vector<std::size_t> cuts = {0, 1, 8, 512, good.size() - 33, good.size() - 32, good.size() - 31, good.size() - 1};
  for (std::size_t at = 97; at < good.size(); at += good.size() / 300) cuts.push_back(at);
  for (std::size_t cut : cuts) {
    write_text(dir + "/cut.h5", good.substr(0, cut));
    Result<io::Checkpoint> r = io::read_checkpoint_file(dir + "/cut.h5");
    EXPECT_FALSE(r) << "truncated at " << cut << " of " << good.size() << " bytes was accepted";
    if (!r) {
      EXPECT_EQ(r.status().code(), ErrorCode::kCorrupt) << r.status().to_string();
    }
  }
  write_text(dir + "/long.h5", good + "x");
  EXPECT_FALSE(io::read_checkpoint_file(dir + "/long.h5"));
}

TEST(CheckpointFaults, AFlippedByteAtAnyOffsetIsDetected) {
  const std::string dir = fresh_dir("flip");
  const std::string good = read_text(real_checkpoint(dir));
  std::vector<std::size_t> offsets = {0, good.size() - 1};
  for (std::size_t at = 0; at < good.size(); at += good.size() / 400 + 1) offsets.push_back(at);
  for (std::size_t k = good.size() - 32; k < good.size(); ++k) offsets.push_back(k);  // every trailer byte
  for (std::size_t at : offsets) {
    for (unsigned char mask : {0x01, 0xff}) {
      std::string bad = good;
      bad[at] = static_cast<char>(bad[at] ^ mask);
      write_text(dir + "/bad.h5", bad);
      EXPECT_FALSE(io::read_checkpoint_file(dir + "/bad.h5")) << "byte " << at << " ^ " << int(mask) << " was accepted";
    }
  }
}

// Behind a valid whole-file CRC (resealed), the per-dataset CRCs still catch a changed array.
TEST(CheckpointFaults, DatasetChecksumCatchesAChangedArrayBehindAValidTrailer) {
  const std::string dir = fresh_dir("dataset_crc");
  const std::string path = real_checkpoint(dir);
  for (const char* name : {"/state/u", "/state/v", "/state/f", "/state/broken", "/state/force_history"}) {
    Result<std::int64_t> at = io::checkpoint_dataset_offset(path, name);
    ASSERT_TRUE(at) << at.status().to_string();
    std::string bad = read_text(path);
    bad[*at + 5] = static_cast<char>(bad[*at + 5] ^ 0x10);
    write_text(dir + "/bad.h5", bad);
    ASSERT_TRUE(io::reseal_checkpoint(dir + "/bad.h5"));
    Result<io::Checkpoint> r = io::read_checkpoint_file(dir + "/bad.h5");
    ASSERT_FALSE(r) << name;
    EXPECT_EQ(r.status().message(), std::string("checksum mismatch in dataset ") + name);
  }
}

TEST(CheckpointFile, WritingDoesNotChangeTheRun) {
  auto plain = Simulation::create(small_scene(), {});
  auto checkpointed = Simulation::create(small_scene(), {});
  ASSERT_TRUE(plain && checkpointed);
  const std::string dir = fresh_dir("no_effect");
  for (int i = 1; i <= 60; ++i) {
    (*plain)->step();
    (*checkpointed)->step();
    if (i % 7 == 0) {
      ASSERT_TRUE((*checkpointed)->write_checkpoint(dir));
    }
  }
  EXPECT_EQ((*plain)->state_hash(), (*checkpointed)->state_hash());
  EXPECT_EQ(io::list_checkpoints(dir).files.size(), 3u);  // keep_checkpoints
  EXPECT_EQ(io::list_checkpoints(dir).files.front().first, 56);
}

// ---- resume equivalence in fresh processes ---------------------------------------------------

TEST(Resume, SigtermStopsWithStatus3AndACheckpointThatResumesBitForBit) {
  const std::int64_t steps = total_steps();
  for (std::int64_t target : {std::int64_t{1}, steps / 3, (2 * steps) / 3}) {
    const std::string dir = fresh_dir("sigterm_" + std::to_string(target));
    bool sent = false;
    Child first = run_fresh(dir, [&](const json& j, pid_t pid) {
      if (!sent && j.value("step", std::int64_t{0}) >= target) ::kill(pid, SIGTERM), sent = true;
    });
    ASSERT_EQ(first.exit_code, 3) << first.err;
    EXPECT_NE(first.err.find("checkpoint " + dir + "/ckpt-"), std::string::npos) << first.err;
    EXPECT_NE(first.err.find("pdsfem run --resume " + dir), std::string::npos) << first.err;
    const json last = events(first, "checkpoint").back();
    EXPECT_FALSE(fs::exists(dir + "/result.json"));
    Child second = resume(dir, 2);
    ASSERT_EQ(second.exit_code, 0) << second.err;
    ASSERT_FALSE(events(second, "resumed").empty());
    EXPECT_EQ(events(second, "resumed")[0]["step"], last["step"]);
    expect_same_run(dir);
  }
}

TEST(Resume, SigkillAtSeveralPointsResumesBitForBitFromTheLastCheckpoint) {
  const std::int64_t steps = total_steps();
  // Right after a checkpoint, between two, and 5 steps before the end: the run stops itself after
  // the target step (PDSFEM_FAULT=stop_at_step) and the SIGKILL lands there, not wherever a loaded
  // machine lets the child run on to (a kill sent on a progress line could land in the final writes).
  ASSERT_GT(steps - 5, steps / 2);
  for (std::int64_t target : {std::int64_t{kEvery}, steps / 2, steps - 5}) {
    const std::string dir = fresh_dir("sigkill_" + std::to_string(target));
    bool sent = false;
    Child first = run_fresh(dir,
                            [&](const json& j, pid_t pid) {
                              if (j.value("event", "") != "fault_stopped") return;
                              EXPECT_EQ(j.value("step", std::int64_t{-1}), target);
                              ::kill(pid, SIGKILL), sent = true;
                            },
                            {{"PDSFEM_FAULT", "stop_at_step:" + std::to_string(target)}});
    ASSERT_TRUE(sent) << "the run never stopped at step " << target << ": " << first.err;
    ASSERT_EQ(first.exit_code, 128 + SIGKILL);
    EXPECT_FALSE(fs::exists(dir + "/result.json"));
    const auto kept = io::list_checkpoints(dir).files;
    ASSERT_FALSE(kept.empty());
    EXPECT_EQ(kept.front().first, target / kEvery * kEvery) << "the newest checkpoint is the last one due";
    Child second = resume(dir, 2);
    ASSERT_EQ(second.exit_code, 0) << second.err;
    expect_same_run(dir);
    // A second, independent resume of a finished folder ends the same way.
    Child third = resume(dir, 1);
    ASSERT_EQ(third.exit_code, 0) << third.err;
    expect_same_run(dir);
  }
}

// The tests above resume on another thread count, but their 1,117-node scene runs every loop on
// one thread. Here the scene is above every serial cut-off and its crack front above the candidate
// gather's (parallel_paths.h): stopped by SIGTERM on 1 thread halfway, resumed on 2, the run must
// end with the uninterrupted 1-thread run's result and histories, and the resumed part must have
// taken the parallel paths.
// A fresh 1-thread run of `scene` stopped by SIGTERM once it reports step steps / 2.
Child stop_halfway(const std::string& dir, const Scene& scene, std::int64_t steps) {
  bool sent = false;
  return run_fresh(
      dir,
      [&](const json& j, pid_t pid) {
        if (!sent && j.value("step", std::int64_t{0}) >= steps / 2) ::kill(pid, SIGTERM), sent = true;
      },
      {}, 1, scene);
}

TEST(Resume, OnTwoThreadsAfterOneEndsBitForBitWhereTheThreadsSplitTheWork) {
  Scene scene = testing::parallel_fracture_scene();
  scene.output = small_scene().output;
  const std::string ref = fresh_dir("parallel_reference");
  Child whole = run_fresh(ref, {}, {}, 1, scene);
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const json reference = json::parse(read_text(ref + "/result.json"));
  const std::int64_t steps = reference["steps"].get<std::int64_t>();
  testing::expect_parallel_model(reference["nodes"].get<std::int64_t>(), reference["tets"].get<std::int64_t>());

  const std::string dir = fresh_dir("parallel_resume");
  Child first = stop_halfway(dir, scene, steps);
  ASSERT_EQ(first.exit_code, 3) << first.err;
  Child second = resume(dir, 2);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  ASSERT_FALSE(events(second, "resumed").empty());
  const std::int64_t resumed_at = events(second, "resumed")[0]["step"].get<std::int64_t>();
  EXPECT_GT(resumed_at, 0);
  EXPECT_LT(resumed_at, steps - kEvery);
  expect_same_run(dir, ref);

  // The resumed part's fronts, from the newest checkpoint's break log.
  Result<io::Checkpoint> last = io::read_checkpoint_file(io::list_checkpoints(dir).files.front().second);
  ASSERT_TRUE(last) << last.status().to_string();
  const testing::FrontCoverage front = testing::front_coverage(scene, last->state, resumed_at);
  std::printf(
      "%lld steps, resumed at %lld on 2 threads; after it the largest front had %lld candidates, %lld "
      "steps above %lld\n",
      static_cast<long long>(steps), static_cast<long long>(resumed_at), static_cast<long long>(front.largest_front),
      static_cast<long long>(front.parallel_steps), static_cast<long long>(testing::kParallelCandidates));
  EXPECT_GT(front.parallel_steps, 0);
}

// `scene` stopped halfway on 1 thread and resumed on `threads` ends with the uninterrupted 1-thread
// run's result, histories and hash; returns that run's result.
json expect_stopped_run_resumes_bit_for_bit(const Scene& scene, const std::string& name, int threads) {
  const std::string ref = fresh_dir(name + "_reference");
  Child whole = run_fresh(ref, {}, {}, 1, scene);
  EXPECT_EQ(whole.exit_code, 0) << whole.err;
  const json reference = json::parse(read_text(ref + "/result.json"));
  const std::string dir = fresh_dir(name + "_resume");
  Child first = stop_halfway(dir, scene, reference["steps"].get<std::int64_t>());
  EXPECT_EQ(first.exit_code, 3) << first.err;
  Child second = resume(dir, threads);
  EXPECT_EQ(second.exit_code, 0) << second.err;
  expect_same_run(dir, ref);
  return reference;
}

// The penalty contact's potential and its pending half kick are not in a checkpoint (they follow
// from u and the sphere): a run stopped halfway through the contact (the 20 ns run lies inside the
// 25 um sphere's 40 ns of contact at 100 m/s) must still end, resumed, with the uninterrupted run's
// result and histories, the energy history included.
TEST(Resume, APenaltyContactRunStoppedDuringTheContactResumesBitForBit) {
  Scene scene = small_scene();
  scene.impactor.contact_law = ContactLaw::kPenalty;
  EXPECT_EQ(expect_stopped_run_resumes_bit_for_bit(scene, "penalty", 1)["contact_law"], "penalty");
}

// A damped run (time.damping; "auto" damps this cracking scene at 0.1) keeps the damping force of
// its last sweep and each dof's booked work in its checkpoints: stopped halfway on 1 thread and
// resumed on 2, it must end with the uninterrupted run's result, hash (which includes the work) and
// energy history. An undamped cracking run (time.damping 0) keeps neither, and resumes likewise.
TEST(Resume, ADampedRunResumesBitForBitWithItsDampingForceAndWork) {
  Scene scene = small_scene();
  const json damped = expect_stopped_run_resumes_bit_for_bit(scene, "damped", 2);
  EXPECT_EQ(damped["damping"]["ratio"].get<double>(), kAutoDamping);
  EXPECT_GT(damped["energy"]["damping_loss"].get<double>(), 0);
  EXPECT_GT(damped["broken_facets"].get<long long>(), 0);
  scene.time.damping = 0;
  const json undamped = expect_stopped_run_resumes_bit_for_bit(scene, "undamped", 2);
  EXPECT_EQ(undamped["energy"]["damping_loss"].get<double>(), 0);
  EXPECT_GT(undamped["broken_facets"].get<long long>(), 0);
}

TEST(Resume, FallsBackToThePreviousGoodCheckpointAndSaysWhy) {
  const std::string dir = fresh_dir("fallback");
  bool sent = false;
  run_fresh(dir, [&](const json& j, pid_t pid) {
    if (!sent && j.value("event", "") == "checkpoint" && j["step"].get<std::int64_t>() >= 3 * kEvery)
      ::kill(pid, SIGKILL), sent = true;
  });
  auto files = io::list_checkpoints(dir).files;
  ASSERT_GE(files.size(), 2u);
  const std::string newest = files[0].second;
  std::string text = read_text(newest);
  write_text(newest, text.substr(0, text.size() / 2));
  write_text(dir + "/ckpt-999999.h5.tmp", "partial");
  Child second = resume(dir, 2);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  // Skipped: the planted partial file and the truncated newest checkpoint. A SIGKILL that lands
  // while the run writes its next checkpoint (a loaded machine reads the event late) leaves a
  // partial file of its own, which must be skipped too.
  auto skipped = events(second, "checkpoint_skipped");
  std::vector<std::string> partial;
  bool saw_newest = false;
  for (const json& s : skipped) {
    const std::string path = s["path"];
    if (path == newest) {
      saw_newest = true;
      EXPECT_NE(s["reason"].get<std::string>().find("trailer"), std::string::npos) << s.dump();
    } else {
      EXPECT_EQ(path.substr(path.size() - 4), ".tmp") << s.dump();
      partial.push_back(path);
    }
  }
  EXPECT_TRUE(saw_newest);
  EXPECT_NE(std::find(partial.begin(), partial.end(), dir + "/ckpt-999999.h5.tmp"), partial.end());
  EXPECT_LE(skipped.size(), 3u);
  EXPECT_EQ(events(second, "resumed")[0]["step"], files[1].first);
  expect_same_run(dir);
}

TEST(Resume, AFolderWhoseCheckpointsAreAllBadIsAnErrorNotARestart) {
  const std::string dir = fresh_dir("all_bad");
  bool sent = false;
  run_fresh(dir, [&](const json& j, pid_t pid) {
    if (!sent && j.value("event", "") == "checkpoint" && j["step"].get<std::int64_t>() >= 2 * kEvery)
      ::kill(pid, SIGKILL), sent = true;
  });
  auto files = io::list_checkpoints(dir).files;
  ASSERT_GE(files.size(), 2u);
  for (const auto& f : files) {
    std::string t = read_text(f.second);
    t[t.size() / 2] ^= 0x40;
    write_text(f.second, t);
  }
  Child c = resume(dir, 1);
  EXPECT_EQ(c.exit_code, 1) << c.err;
  EXPECT_NE(c.err.find("no usable checkpoint in " + dir), std::string::npos) << c.err;
  for (const auto& f : files)
    EXPECT_NE(c.err.find(f.second + ": whole-file checksum mismatch"), std::string::npos) << c.err;
  EXPECT_FALSE(fs::exists(dir + "/result.json"));
}

TEST(Resume, StageTimesComeBackByNameAndAnUnknownStageIsRefused) {
  auto sim = Simulation::create(small_scene(), {});
  ASSERT_TRUE(sim);
  for (int i = 0; i < 20; ++i) (*sim)->step();
  const std::string dir = fresh_dir("stage_names");
  write_text(dir + "/scene.json", scene_to_json(small_scene()).dump());
  ASSERT_TRUE((*sim)->write_checkpoint(dir));
  const std::string path = io::list_checkpoints(dir).files.front().second;
  Result<io::Checkpoint> c = io::read_checkpoint_file(path);
  ASSERT_TRUE(c) << c.status().to_string();
  // Reversed and renamed copies of the same checkpoint.
  io::CheckpointMeta reversed = c->meta, renamed = c->meta;
  std::reverse(reversed.wall.stage_seconds.begin(), reversed.wall.stage_seconds.end());
  for (auto& [name, seconds] : reversed.wall.stage_seconds) seconds = name == "fracture" ? 40.0 : 1.0;
  for (auto& [name, seconds] : renamed.wall.stage_seconds)
    if (name == "fracture") name = "fracturing";
  ASSERT_TRUE(io::write_checkpoint_file(path, reversed, c->state));
  SimulationOptions options;
  options.out_dir = dir;
  auto resumed = Simulation::resume(dir, options);
  ASSERT_TRUE(resumed) << resumed.status().to_string();
  ASSERT_TRUE((*resumed)->run());
  json result = json::parse(read_text(dir + "/result.json"));
  EXPECT_GE(result["stage_seconds"]["fracture"].get<double>(), 40.0) << result["stage_seconds"].dump();
  EXPECT_LT(result["stage_seconds"]["forces"].get<double>(), 40.0) << result["stage_seconds"].dump();
  ASSERT_TRUE(io::write_checkpoint_file(path, renamed, c->state));
  fs::remove(dir + "/result.json");
  auto refused = Simulation::resume(dir, options);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.status().message().find("fracturing"), std::string::npos) << refused.status().to_string();
}

TEST(Resume, AFolderWithoutCheckpointsExitsWith2) {
  const std::string dir = fresh_dir("none");
  write_text(dir + "/scene.json", scene_to_json(small_scene()).dump());
  Child c = resume(dir, 1);
  EXPECT_EQ(c.exit_code, 2) << c.err;
  EXPECT_NE(c.err.find("holds no checkpoint"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("pdsfem run " + dir + "/scene.json --out " + dir), std::string::npos) << c.err;
  EXPECT_EQ(resume(dir + "/missing", 1).exit_code, 2);
}

// ---- crashes while writing, and a full disk -------------------------------------------------

TEST(CheckpointFaults, AWriterKilledAtEachStageLeavesThePreviousCheckpointUsable) {
  for (const char* stage :
       {"after_create", "after_data", "after_close", "after_trailer", "after_fsync", "after_rename"}) {
    const std::string dir = fresh_dir(std::string("killed_") + stage);
    Child first = run_fresh(dir, {}, {{"PDSFEM_FAULT", std::string(stage) + ":2"}});
    ASSERT_EQ(first.exit_code, 86) << stage << ": " << first.err;
    ASSERT_EQ(events(first, "checkpoint").size(), 1u) << stage;  // the second was never reported
    Result<io::Checkpoint> previous = io::read_checkpoint_file(dir + "/" + io::checkpoint_file_name(kEvery));
    ASSERT_TRUE(previous) << stage << ": " << previous.status().to_string();
    const bool renamed = std::string(stage) == "after_rename";
    EXPECT_EQ(fs::exists(dir + "/" + io::checkpoint_file_name(2 * kEvery)), renamed) << stage;
    Child second = resume(dir, 2);
    ASSERT_EQ(second.exit_code, 0) << stage << ": " << second.err;
    EXPECT_EQ(events(second, "resumed")[0]["step"], renamed ? 2 * kEvery : kEvery) << stage;
    EXPECT_EQ(events(second, "checkpoint_skipped").size(), renamed ? 0u : 1u) << stage;  // the .tmp
    expect_same_run(dir);
  }
}

TEST(CheckpointFaults, AFullDiskIsAClearErrorAndKeepsThePreviousCheckpoint) {
  const std::string dir = fresh_dir("full_disk");
  const bool mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=4m") == 0;
  // The run dies right after its first checkpoint is in place (exit 86), leaving exactly that one: a
  // SIGKILL sent on its "checkpoint" line could come after a second on a loaded machine.
  Child first = run_fresh(dir, {}, {{"PDSFEM_FAULT", "after_rename:1"}});
  ASSERT_EQ(first.exit_code, 86) << first.err;
  auto files = io::list_checkpoints(dir).files;
  ASSERT_EQ(files.size(), 1u);
  const std::uintmax_t size = fs::file_size(files[0].second);
  std::function<void()> limit;
  if (mounted) {
    // Fill the file system, then free about half a checkpoint's room: the write fails partway
    // through its data, not at its first byte (an HDF5 file closed after such a failure stayed
    // open in the library, whose exit handler then crashed: exit 139 instead of 1).
    {
      std::ofstream filler(dir + "/filler", std::ios::binary);
      std::string block(4096, 'x');
      while (filler.write(block.data(), block.size())) filler.flush();
    }
    fs::resize_file(dir + "/filler", fs::file_size(dir + "/filler") - size / 2 / 4096 * 4096);
  } else {
    // No tmpfs here (not root): the file-size limit gives the same failed write (EFBIG).
    limit = [size] {
      ::signal(SIGXFSZ, SIG_IGN);
      rlimit r{size / 2, size / 2};
      ::setrlimit(RLIMIT_FSIZE, &r);
    };
  }
  Child second = resume(dir, 1, limit);
  EXPECT_EQ(second.exit_code, 1) << second.err;
  EXPECT_NE(second.err.find(mounted ? "No space left on device" : "File too large"), std::string::npos) << second.err;
  EXPECT_NE(second.err.find("the newest good checkpoint is still " + files[0].second), std::string::npos) << second.err;
  auto after = io::list_checkpoints(dir);
  EXPECT_TRUE(after.partial.empty());
  ASSERT_EQ(after.files.size(), 1u);
  EXPECT_TRUE(io::read_checkpoint_file(files[0].second));
  fs::remove(dir + "/filler");
  Child third = resume(dir, 2);
  EXPECT_EQ(third.exit_code, 0) << third.err;
  expect_same_run(dir);
  if (mounted) ::umount(dir.c_str());
}

}  // namespace
}  // namespace pdsfem

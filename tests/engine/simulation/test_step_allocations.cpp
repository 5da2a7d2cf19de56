// A cracking step allocates no memory of its own (the speed issue: "allocate nothing per step").
// Every operator new of this test binary is counted. After the first breaks, a step may allocate only
// where one of its lists (the front, the candidates, the passing set, the break log) outgrows its
// capacity, which then at least doubles: a few times a list over the run. So fewer than half of the
// breaking steps may allocate (an allocation in every breaking step fails that), and fewer than half
// of the steps that sample the energy and break nothing (an allocation in every sample fails that).
// The engine before this test allocated in 209 of these 232 steps (1,184 allocations), now in 52 (111).
// A decomposed run's ranks (threads of this process, each counting its own) allocated in all 232
// (about 3,300 allocations a rank: each collective's vectors) before their buffers were kept, and
// now in 61-67 (144-148): the threaded run's list growth and the collectives' buffers' own. With
// "collide" faces, whose steps gather the whole u and v, 80-81 of the 232 (222 of which break).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "engine/parallel/thread_ranks.h"
#include "engine/simulation/cracking_scene.h"
#include "pdsfem/simulation.h"
#include "simulation/simulation_impl.h"

namespace {
std::atomic<long long> g_allocations{0};   // every thread's
thread_local long long t_allocations = 0;  // this thread's

void* counted(std::size_t size, std::size_t align = 0) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_allocations;
  void* p = align > alignof(std::max_align_t)
                ? std::aligned_alloc(align, (std::max<std::size_t>(size, 1) + align - 1) / align * align)
                : std::malloc(size ? size : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t size) { return counted(size); }
void* operator new[](std::size_t size) { return counted(size); }
void* operator new(std::size_t size, std::align_val_t a) { return counted(size, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t size, std::align_val_t a) { return counted(size, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace pdsfem {
namespace {

// What one run's steps after its first breaks allocated.
struct StepCounts {
  long long steps = 0, breaking_steps = 0, allocating_steps = 0, allocations = 0;
  long long quiet_samples = 0, allocating_quiet_samples = 0;  // steps that sample the energy and break nothing
  std::string state_hash;
};

// Steps `sim` to its end time, counting what `allocations()` says each step allocated, then
// finishes the run (for the state hash).
template <typename Counter>
StepCounts count_steps(Simulation& sim, const Counter& allocations_so_far) {
  StepCounts c;
  auto& impl = sim.internals();
  const double end_time = impl.scene.time.end_time;
  std::int64_t broken_before = -1;
  while (impl.state.time < end_time) {
    const long long before = allocations_so_far();
    const std::size_t samples_before = impl.state.energy_history.size();
    sim.step();
    const long long made = allocations_so_far() - before;
    const std::int64_t broken = static_cast<std::int64_t>(impl.state.break_edge.size());
    if (broken_before > 0) {  // from the step after the first breaks on
      ++c.steps;
      c.breaking_steps += broken > broken_before ? 1 : 0;
      c.allocating_steps += made > 0 ? 1 : 0;
      c.allocations += made;
      if (broken == broken_before && impl.state.energy_history.size() > samples_before) {
        ++c.quiet_samples;
        c.allocating_quiet_samples += made > 0 ? 1 : 0;
      }
    }
    broken_before = broken;
  }
  const Status finished = sim.run();
  if (!finished) std::fprintf(stderr, "%s\n", finished.to_string().c_str());
  c.state_hash = sim.state_hash();
  return c;
}

// `quiet`: whether the run has steps that sample the energy and break nothing (with "collide"
// faces the small impact breaks in nearly every step, so it has none).
// `share`: the most of the breaking steps that may allocate. A damped run breaks in fewer steps
// (111 of 254 against 142 of 232) and spreads the same lists' growth over them: 57 of its steps
// allocate (113 allocations, each a list's growth, traced), so it is held to three quarters; a
// stable sort's buffer in every breaking step, as the first form of its correction had, makes 132
// of its steps allocate (224 allocations) and fails that too.
void expect_few_allocating_steps(const StepCounts& c, const std::string& run, bool quiet = true, double share = 0.5) {
  std::printf(
      "%s: %lld steps after the first breaks, %lld of them breaking; %lld allocated (%lld allocations); "
      "%lld of the %lld steps that sampled the energy and broke nothing allocated\n",
      run.c_str(), c.steps, c.breaking_steps, c.allocating_steps, c.allocations, c.allocating_quiet_samples,
      c.quiet_samples);
  ASSERT_GT(c.steps, 100) << run;
  ASSERT_GT(c.breaking_steps, 20) << run;
  if (quiet) {
    ASSERT_GT(c.quiet_samples, 5) << run;
  }
  // An allocation in every step, or in every breaking step, allocates in all the breaking steps; a
  // list's growth allocates in far fewer.
  EXPECT_LT(static_cast<double>(c.allocating_steps), share * static_cast<double>(c.breaking_steps)) << run;
  // A sample that breaks nothing allocates only where a list grows (the energy history, a candidate
  // list): an allocation in every sample fails this.
  if (quiet) {
    EXPECT_LT(c.allocating_quiet_samples, c.quiet_samples / 2) << run;
  }
}

// `damping`: time.damping, whose steps add the breaks' record of the gradients they replace, its
// sorted order, and over ranks an exchange of the ghosts' velocities.
Scene cracking_scene_with(ClosedFaces faces, double damping = 0) {
  Scene s = testing::cracking_scene();
  s.fracture.closed_faces = faces;
  s.time.damping = damping;
  return s;
}

StepCounts threaded_run(int threads, ClosedFaces faces = ClosedFaces::kCarry, double damping = 0) {
  SimulationOptions options;
  options.threads = threads;
  Result<std::unique_ptr<Simulation>> sim = Simulation::create(cracking_scene_with(faces, damping), options);
  if (!sim.is_ok()) return {};
  return count_steps(**sim, [] { return g_allocations.load(); });
}

TEST(StepAllocations, ACrackingStepAllocatesOnlyWhereAListOutgrowsItsCapacityOnOneAndTwoThreads) {
  for (int threads : {1, 2}) {
    const StepCounts c = threaded_run(threads);
    ASSERT_FALSE(c.state_hash.empty()) << "the cracking scene did not build";
    expect_few_allocating_steps(c, std::to_string(threads) + " thread(s)");
  }
  const StepCounts damped = threaded_run(2, ClosedFaces::kCarry, 0.1);
  ASSERT_FALSE(damped.state_hash.empty()) << "the damped cracking scene did not build";
  expect_few_allocating_steps(damped, "2 threads, time.damping 0.1", true, 0.75);
}

// The decomposed run's steps add the collectives: the halo exchange, the contact's and the fracture
// stage's shares and gathers, the energies' distributed sums, and with "collide" faces the whole
// u's and v's gathers each step. Each rank is a thread of this process (ThreadRanks) on one OpenMP
// thread, and counts what its own thread allocates. The run must end on the threaded run's state
// hash: the ranks really ran the decomposed path, and ran it right.
TEST(StepAllocations, ADecomposedCrackingStepAllocatesOnlyWhereAListOutgrowsItsCapacityOnTwoAndThreeRanks) {
  struct Case {
    int ranks;
    ClosedFaces faces;
    double damping;
  };
  for (const Case& run : {Case{2, ClosedFaces::kCarry, 0}, Case{3, ClosedFaces::kCarry, 0},
                          Case{2, ClosedFaces::kCollide, 0}, Case{2, ClosedFaces::kCarry, 0.1}}) {
    const std::string faces = std::string(closed_faces_name(run.faces)) + (run.damping > 0 ? ", time.damping 0.1" : "");
    const std::string threaded = threaded_run(1, run.faces, run.damping).state_hash;
    ASSERT_FALSE(threaded.empty()) << "the cracking scene did not build";
    testing::ThreadRanks group(run.ranks);
    std::vector<StepCounts> counts(static_cast<std::size_t>(run.ranks));
    group.run_each(cracking_scene_with(run.faces, run.damping), [&counts](int r, Simulation& sim) {
      counts[static_cast<std::size_t>(r)] = count_steps(sim, [] { return t_allocations; });
    });
    for (int r = 0; r < run.ranks; ++r) {
      const std::string name = "rank " + std::to_string(r) + " of " + std::to_string(run.ranks) + ", " + faces;
      const StepCounts& c = counts[static_cast<std::size_t>(r)];
      EXPECT_EQ(c.state_hash, threaded) << name;
      expect_few_allocating_steps(c, name, run.faces == ClosedFaces::kCarry, run.damping > 0 ? 0.75 : 0.5);
    }
  }
}

}  // namespace
}  // namespace pdsfem

// A cracking step allocates no memory of its own (the speed issue: "allocate nothing per step").
// Every operator new of this test binary is counted. After the first breaks, a step may allocate only
// where one of its lists (the front, the candidates, the passing set, the break log) outgrows its
// capacity, which then at least doubles: a few times a list over the run. So fewer than half of the
// breaking steps may allocate (an allocation in every breaking step fails that), and fewer than half
// of the steps that sample the energy and break nothing (an allocation in every sample fails that).
// The engine before this test allocated in 209 of these 232 steps (1,184 allocations), now in 52 (111).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "engine/simulation/cracking_scene.h"
#include "pdsfem/simulation.h"
#include "simulation/simulation_impl.h"

namespace {
std::atomic<long long> g_allocations{0};

void* counted(std::size_t size, std::size_t align = 0) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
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

void count_steps(int threads) {
  SimulationOptions options;
  options.threads = threads;
  Result<std::unique_ptr<Simulation>> sim = Simulation::create(testing::cracking_scene(), options);
  ASSERT_TRUE(sim.is_ok()) << sim.status().to_string();
  auto& impl = (*sim)->internals();
  const double end_time = impl.scene.time.end_time;
  long long steps = 0, breaking_steps = 0, allocating_steps = 0, allocations = 0;
  long long quiet_samples = 0, allocating_quiet_samples = 0;  // steps that sample the energy and break nothing
  std::int64_t broken_before = -1;
  while (impl.state.time < end_time) {
    const long long before = g_allocations.load();
    const std::size_t samples_before = impl.state.energy_history.size();
    (*sim)->step();
    const long long made = g_allocations.load() - before;
    const std::int64_t broken = static_cast<std::int64_t>(impl.state.break_edge.size());
    if (broken_before > 0) {  // from the step after the first breaks on
      ++steps;
      breaking_steps += broken > broken_before ? 1 : 0;
      allocating_steps += made > 0 ? 1 : 0;
      allocations += made;
      if (broken == broken_before && impl.state.energy_history.size() > samples_before) {
        ++quiet_samples;
        allocating_quiet_samples += made > 0 ? 1 : 0;
      }
    }
    broken_before = broken;
  }
  std::printf(
      "%d thread(s): %lld steps after the first breaks, %lld of them breaking; %lld allocated "
      "(%lld allocations); %lld of the %lld steps that sampled the energy and broke nothing allocated\n",
      threads, steps, breaking_steps, allocating_steps, allocations, allocating_quiet_samples, quiet_samples);
  ASSERT_GT(steps, 100);
  ASSERT_GT(breaking_steps, 20);
  ASSERT_GT(quiet_samples, 5);
  // An allocation in every step, or in every breaking step, allocates in all the breaking steps; a
  // list's growth allocates in far fewer.
  EXPECT_LT(allocating_steps, breaking_steps / 2) << threads << " thread(s)";
  // A sample that breaks nothing allocates only where a list grows (the energy history, a candidate
  // list): an allocation in every sample fails this.
  EXPECT_LT(allocating_quiet_samples, quiet_samples / 2) << threads << " thread(s)";
}

TEST(StepAllocations, ACrackingStepAllocatesOnlyWhereAListOutgrowsItsCapacityOnOneAndTwoThreads) {
  count_steps(1);
  count_steps(2);
}

}  // namespace
}  // namespace pdsfem

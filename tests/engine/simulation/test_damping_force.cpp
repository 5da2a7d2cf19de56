// time.damping's force -beta K w, w the half-step velocity, is taken from the change of the elastic
// forces between sweeps (K is linear), not from a second sweep of v. These tests hold it to the
// direct product at every step of a cracking run, the steps whose breaks change K included, and
// over ranks to the threaded run's bits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "engine/parallel/thread_ranks.h"
#include "engine/simulation/cracking_scene.h"
#include "pdsfem/simulation.h"
#include "physics/elastic_force.h"
#include "simulation/simulation_impl.h"

namespace pdsfem {
namespace {

Scene damped_cracking_scene() {
  Scene s = testing::cracking_scene();
  s.time.damping = 0.1;
  return s;
}

// At every step, the damping force the step's kicks used against (beta / dt) (-K (u_{n+1} - u_n)),
// -K from a sweep of the step's displacement change with the gradients after its breaks, dof by
// dof, relative to the step's largest. The two differ by round-off; where a break changed K and the
// difference kept the old K of the tets it changed, they differ by (beta / dt) (K' - K) u_n, far
// more than the force itself. The run must also have steps where one tet changes twice (the
// correction must start from its gradient before the first change) and closed faces whose springs
// push (the damping must leave them out).
TEST(DampingForce, IsMinusBetaKTimesTheHalfStepVelocityAtEveryStepAlsoWhereBreaksChangeK) {
  SimulationOptions options;
  options.threads = 2;
  Result<std::unique_ptr<Simulation>> sim = Simulation::create(damped_cracking_scene(), options);
  ASSERT_TRUE(sim.is_ok()) << sim.status().to_string();
  auto& impl = (*sim)->internals();
  ASSERT_GT(impl.damping_beta, 0);
  const std::int64_t n3 = 3 * impl.model.nodes;
  std::vector<double> before(n3), du(n3), minus_k_du(n3), springs(n3);
  long long steps = 0, breaking_steps = 0, twice_changed_steps = 0, pushing_springs_steps = 0;
  std::vector<std::int64_t> changed;
  double worst = 0, worst_breaking = 0;
  while (impl.state.time < impl.scene.time.end_time) {
    before = impl.state.u;
    const std::int64_t broken = impl.state.broken_count;
    const std::size_t logged = impl.state.break_edge.size();
    (*sim)->step();
    changed.clear();
    for (std::size_t b = logged; b < impl.state.break_edge.size(); ++b) {
      const std::int32_t edge = impl.state.break_edge[b];
      for (std::int64_t k = impl.model.edge_facet_begin[edge]; k < impl.model.edge_facet_begin[edge + 1]; ++k)
        changed.push_back(impl.model.edge_facets[k] / 6);
    }
    std::sort(changed.begin(), changed.end());
    if (std::adjacent_find(changed.begin(), changed.end()) != changed.end()) ++twice_changed_steps;
    if (impl.fracture->add_closure_forces(impl.state.u.data(), springs.data()) > 0) ++pushing_springs_steps;
    for (std::int64_t i = 0; i < n3; ++i) du[i] = impl.state.u[i] - before[i];
    physics::elastic_forces(impl.model, du.data(), minus_k_du.data());
    const double scale = impl.damping_beta / impl.dt;
    double largest = 0, off = 0;
    for (std::int64_t i = 0; i < n3; ++i) {
      const double expected = scale * minus_k_du[i];
      largest = std::max(largest, std::abs(expected));
      off = std::max(off, std::abs(impl.state.damping_force[i] - expected));
    }
    if (largest == 0) continue;  // before the sphere touches
    const double relative = off / largest;
    ++steps;
    worst = std::max(worst, relative);
    if (impl.state.broken_count > broken) ++breaking_steps, worst_breaking = std::max(worst_breaking, relative);
    ASSERT_LT(relative, 1e-12) << "step " << impl.state.step << (impl.state.broken_count > broken ? ", breaking" : "");
  }
  std::printf(
      "%lld steps, %lld of them breaking (%lld with a tet changed twice), %lld with closed faces pushing: "
      "largest departure %.3g of the largest damping force (%.3g where breaks changed K)\n",
      steps, breaking_steps, twice_changed_steps, pushing_springs_steps, worst, worst_breaking);
  EXPECT_GT(steps, 200);
  EXPECT_GT(breaking_steps, 50);
  EXPECT_GT(twice_changed_steps, 0);
  EXPECT_GT(pushing_springs_steps, 50);
}

// The same damped cracking run over 2 and 3 ranks (threads of this process): a changed tet's
// correction reads its ghost nodes' w, so each rank must end on the threaded run's state hash.
TEST(DampingForce, ADampedCrackingRunOverRanksEndsOnTheThreadedRunsBits) {
  std::string threaded;
  {
    SimulationOptions options;
    options.threads = 1;
    Result<std::unique_ptr<Simulation>> sim = Simulation::create(damped_cracking_scene(), options);
    ASSERT_TRUE(sim.is_ok()) << sim.status().to_string();
    ASSERT_TRUE((*sim)->run().is_ok());
    ASSERT_GT((*sim)->internals().state.broken_count, 100);
    threaded = (*sim)->state_hash();
  }
  for (int size : {2, 3}) {
    testing::ThreadRanks group(size);
    std::vector<std::string> hashes(static_cast<std::size_t>(size));
    group.run_each(damped_cracking_scene(), [&hashes](int r, Simulation& sim) {
      if (!sim.run().is_ok()) {  // the other ranks would wait for this one forever
        std::fprintf(stderr, "rank %d did not run\n", r);
        std::abort();
      }
      hashes[static_cast<std::size_t>(r)] = sim.state_hash();
    });
    for (int r = 0; r < size; ++r)
      EXPECT_EQ(hashes[static_cast<std::size_t>(r)], threaded) << "rank " << r << " of " << size;
  }
}

}  // namespace
}  // namespace pdsfem

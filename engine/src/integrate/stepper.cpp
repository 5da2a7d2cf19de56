#include "integrate/stepper.h"

#include <chrono>

namespace pdsfem::integrate {

// Below this many dofs a parallel loop costs more than it saves.
constexpr std::int64_t kParallelDofs = 30000;

void advance(const SchemeTable& scheme, double dt, const model::Model& m, Dofs d, const std::function<void()>& forces,
             double* seconds) {
  using Clock = std::chrono::steady_clock;
  const std::int64_t n3 = 3 * m.nodes;
  const double* w = m.inverse_mass_dof.data();
  for (const Operation& op : scheme.operations) {
    const double c = op.coefficient * dt;
    if (!op.drift && !*d.forces_valid) {
      forces();
      *d.forces_valid = true;
    }
    const auto t0 = Clock::now();
    double* u = d.u;
    double* v = d.v;
    const double* f = d.f;
    if (op.drift) {
#pragma omp parallel for schedule(static) if (n3 > kParallelDofs)
      for (std::int64_t i = 0; i < n3; ++i) u[i] += c * v[i];
      *d.forces_valid = false;
    } else {
#pragma omp parallel for schedule(static) if (n3 > kParallelDofs)
      for (std::int64_t i = 0; i < n3; ++i) v[i] += c * f[i] * w[i];
    }
    if (seconds) *seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
}

}  // namespace pdsfem::integrate

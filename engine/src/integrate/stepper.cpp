#include "integrate/stepper.h"

#include <chrono>

namespace pdsfem::integrate {

void advance(const SchemeTable& scheme, double dt, const model::Model& m, Dofs d, const std::function<void()>& forces,
             double* seconds, const std::function<void()>& at_final_positions) {
  using Clock = std::chrono::steady_clock;
  const std::int64_t first = d.begin, n3 = d.end < 0 ? 3 * m.nodes : d.end;
  const double* w = m.inverse_mass_dof.data();
  std::size_t last_drift = 0;
  for (std::size_t k = 0; k < scheme.operations.size(); ++k)
    if (scheme.operations[k].drift) last_drift = k;
  for (std::size_t k = 0; k < scheme.operations.size(); ++k) {
    const Operation& op = scheme.operations[k];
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
#pragma omp parallel for schedule(static) if (n3 - first > kParallelDofs)
      for (std::int64_t i = first; i < n3; ++i) u[i] += c * v[i];
      *d.forces_valid = false;
      if (d.after_drift) d.after_drift();
    } else if (d.damping) {
      const double* fd = d.damping;
      double* work = d.damping_work;
#pragma omp parallel for schedule(static) if (n3 - first > kParallelDofs)
      for (std::int64_t i = first; i < n3; ++i) {
        const double before = v[i];
        v[i] = before + c * (f[i] + fd[i]) * w[i];
        work[i] += 0.5 * c * fd[i] * (before + v[i]);
      }
    } else {
#pragma omp parallel for schedule(static) if (n3 - first > kParallelDofs)
      for (std::int64_t i = first; i < n3; ++i) v[i] += c * f[i] * w[i];
    }
    if (seconds) *seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    if (k == last_drift && at_final_positions) at_final_positions();
  }
}

}  // namespace pdsfem::integrate

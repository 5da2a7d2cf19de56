// One step of a splitting scheme on the glass's degrees of freedom. See scheme.h for the contract.
#pragma once

#include <cstdint>
#include <functional>

#include "integrate/scheme.h"
#include "model/model.h"

namespace pdsfem::integrate {

// Below this many dofs a parallel loop over them costs more than it saves.
constexpr std::int64_t kParallelDofs = 30000;

struct Dofs {
  double* u;
  double* v;
  double* f;
  bool* forces_valid;
  // The dofs this process advances, [begin, end); end < 0: all of them. A rank of a decomposed run
  // advances its own nodes' and has its ghosts' displacements sent after each drift.
  std::int64_t begin = 0, end = -1;
  std::function<void()> after_drift = {};
  // A damping force (null: none) the kicks add to f, and where each dof books its work: a kick's
  // share of the kinetic energy change, c f_d . (v_before + v_after) / 2, exactly the part of
  // c (f + f_d) . (v_before + v_after) / 2 that f_d does, so the ledger closes as without it.
  const double* damping = nullptr;
  double* damping_work = nullptr;
};

// Applies the scheme's drifts and kicks; `forces` must fill dofs.f from dofs.u. Time spent in
// drifts and kicks is added to *seconds when it is not null. `at_final_positions`, when given, is
// called once, right after the step's last drift, when u has its end-of-step value and before any
// force is computed there: a change to the model it makes (a break) is seen by that force sweep,
// so one sweep serves the step's last kick and the next step's first.
void advance(const SchemeTable& scheme, double dt, const model::Model& m, Dofs dofs,
             const std::function<void()>& forces, double* seconds = nullptr,
             const std::function<void()>& at_final_positions = {});

}  // namespace pdsfem::integrate

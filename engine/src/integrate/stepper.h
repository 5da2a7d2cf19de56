// One step of a splitting scheme on the glass's degrees of freedom. See scheme.h for the contract.
#pragma once

#include <functional>

#include "integrate/scheme.h"
#include "model/model.h"

namespace pdsfem::integrate {

struct Dofs {
  double* u;
  double* v;
  double* f;
  bool* forces_valid;
};

// Applies the scheme's drifts and kicks; `forces` must fill dofs.f from dofs.u. Time spent in
// drifts and kicks is added to *seconds when it is not null.
void advance(const SchemeTable& scheme, double dt, const model::Model& m, Dofs dofs,
             const std::function<void()>& forces, double* seconds = nullptr);

}  // namespace pdsfem::integrate

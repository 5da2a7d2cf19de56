// Explicit symplectic splitting schemes as sequences of drifts D(c): x += c h v and kicks
// K(c): v += c h a(x). Contract of one step of size h: it starts from (x_n, v_n) at t_n with the
// forces of x_n cached when the cache is valid, and ends at (x_{n+1}, v_{n+1}) at t_n + h with the
// forces of x_{n+1} cached (the last operation of every scheme here is a kick that follows a drift,
// so a restart needs only x, v, and a force evaluation). Stability limits are derived from the
// coefficients (harmonic oscillator, |trace| of the one-step matrix < 2), not typed in.
#pragma once

#include <vector>

#include "pdsfem/scene.h"

namespace pdsfem::integrate {

struct Operation {
  bool drift;  // true: D(c), false: K(c)
  double coefficient;
};

struct SchemeTable {
  Scheme scheme;
  const char* name;
  int order;
  std::vector<Operation> operations;
  int force_evaluations;   // per step, with the last force of a step reused by the next
  double stability_limit;  // largest omega * h for which the scheme is stable
};

const SchemeTable& scheme_table(Scheme scheme);

// Largest omega * h at which the operation sequence is stable for x'' = -omega^2 x.
double stability_limit(const std::vector<Operation>& operations);

}  // namespace pdsfem::integrate

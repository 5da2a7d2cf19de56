// Coefficient tables of the schemes. Leapfrog is velocity Verlet (kick-drift-kick). Forest-Ruth
// (1990) and PEFRL (Omelyan, Mryglod and Folk 2002, position-extended Forest-Ruth-like) are
// fourth-order symmetric compositions. "bilateral" follows the study's description of Casetti's
// algorithm: a non-symmetric map followed by its adjoint, one cycle covering two half steps. The
// map here is Ruth's third-order kick-drift scheme (1983); composing it with its adjoint gives a
// symmetric, fourth-order method.
#include "integrate/scheme.h"

#include <cmath>
#include <stdexcept>

namespace pdsfem::integrate {
namespace {

std::vector<Operation> merge(std::vector<Operation> ops) {
  std::vector<Operation> out;
  for (const Operation& op : ops) {
    if (!out.empty() && out.back().drift == op.drift)
      out.back().coefficient += op.coefficient;
    else
      out.push_back(op);
  }
  return out;
}

int count_force_evaluations(const std::vector<Operation>& ops) {
  int count = 0;
  bool valid = true;  // the forces of the step's start are cached
  for (const Operation& op : ops) {
    if (op.drift)
      valid = false;
    else if (!valid)
      ++count, valid = true;
  }
  return count;
}

std::vector<Operation> bilateral_ruth() {
  const double c[3] = {7.0 / 24.0, 3.0 / 4.0, -1.0 / 24.0};
  const double d[3] = {2.0 / 3.0, -2.0 / 3.0, 1.0};
  std::vector<Operation> ops;
  for (int i = 0; i < 3; ++i) ops.push_back({false, 0.5 * c[i]}), ops.push_back({true, 0.5 * d[i]});
  for (int i = 2; i >= 0; --i) ops.push_back({true, 0.5 * d[i]}), ops.push_back({false, 0.5 * c[i]});
  return merge(ops);
}

SchemeTable make(Scheme scheme, const char* name, int order, std::vector<Operation> ops) {
  ops = merge(ops);
  if (ops.back().drift) throw std::logic_error("a scheme must end with a kick");
  return {scheme, name, order, ops, count_force_evaluations(ops), stability_limit(ops)};
}

std::vector<SchemeTable> build_tables() {
  const double theta = 1.0 / (2.0 - std::cbrt(2.0));
  const double xi = 0.1786178958448091, lambda = -0.2123418310626054, chi = -0.06626458266981849;
  std::vector<SchemeTable> tables;
  tables.push_back(make(Scheme::kLeapfrog, "leapfrog", 2, {{false, 0.5}, {true, 1.0}, {false, 0.5}}));
  // Forest-Ruth in kick-first form so that a step ends with a kick after a drift.
  tables.push_back(make(Scheme::kForestRuth, "forest_ruth", 4,
                        {{false, theta / 2},
                         {true, theta},
                         {false, (1 - theta) / 2},
                         {true, 1 - 2 * theta},
                         {false, (1 - theta) / 2},
                         {true, theta},
                         {false, theta / 2}}));
  // PEFRL in its kick-first form (drifts and kicks exchanged), which keeps the order and the
  // stability limit and ends each step on a kick.
  tables.push_back(make(Scheme::kPefrl, "pefrl", 4,
                        {{false, xi},
                         {true, (1 - 2 * lambda) / 2},
                         {false, chi},
                         {true, lambda},
                         {false, 1 - 2 * (chi + xi)},
                         {true, lambda},
                         {false, chi},
                         {true, (1 - 2 * lambda) / 2},
                         {false, xi}}));
  tables.push_back(make(Scheme::kBilateral, "bilateral", 4, bilateral_ruth()));
  return tables;
}

}  // namespace

double stability_limit(const std::vector<Operation>& ops) {
  auto trace = [&](double z) {
    double a = 1, b = 0, c = 0, d = 1;  // [x; v] -> [[a b][c d]] [x; v], omega = 1, h = z
    for (const Operation& op : ops) {
      if (op.drift)
        a += op.coefficient * z * c, b += op.coefficient * z * d;
      else
        c -= op.coefficient * z * a, d -= op.coefficient * z * b;
    }
    return a + d;
  };
  double z = 0;
  const double step = 1e-3;
  while (std::abs(trace(z + step)) < 2.0) {
    z += step;
    if (z > 100) throw std::logic_error("scheme stability limit not found");
  }
  double lo = z, hi = z + step;
  for (int i = 0; i < 60; ++i) {
    double mid = 0.5 * (lo + hi);
    (std::abs(trace(mid)) < 2.0 ? lo : hi) = mid;
  }
  return lo;
}

const SchemeTable& scheme_table(Scheme scheme) {
  static const std::vector<SchemeTable> tables = build_tables();
  for (const SchemeTable& t : tables)
    if (t.scheme == scheme) return t;
  throw std::logic_error("unknown scheme");
}

}  // namespace pdsfem::integrate

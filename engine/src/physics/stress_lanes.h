// Four tets' stresses in vector lanes (GCC vector extensions: AVX2 where the caller's clone has it,
// pairs of SSE2 otherwise), shared by the force sweep (elastic_force.cpp) and the fracture stage's
// own stress pass (griffith.cpp): every lane does exactly the scalar arithmetic, so a lane's bits
// are the scalar code's, and the pass gives the same stresses, energies and flags wherever it runs.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "model/model.h"
#include "physics/griffith.h"

#pragma GCC diagnostic ignored "-Wpsabi"  // Lanes never cross a call: every user is always_inline

namespace pdsfem::physics::lanes4 {

typedef double Lanes __attribute__((vector_size(32)));
typedef std::int64_t LaneMask __attribute__((vector_size(32)));

__attribute__((always_inline)) inline Lanes lanes_of(double x) { return Lanes{x, x, x, x}; }
__attribute__((always_inline)) inline Lanes lanes(double a, double b, double c, double d) { return Lanes{a, b, c, d}; }
__attribute__((always_inline)) inline Lanes lanes_abs(Lanes x) { return x < 0 ? -x : x; }
__attribute__((always_inline)) inline Lanes lanes_max(Lanes a, Lanes b) { return a < b ? b : a; }  // std::max
__attribute__((always_inline)) inline Lanes lanes_sqrt(Lanes x) {
  return Lanes{std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3])};
}

// The nucleation filter's trigonometry-free tests (tensile_stress_may_reach): a lane is set where
// one of them proves the largest principal stress below the threshold.
__attribute__((always_inline)) inline LaneMask proven_below(const Lanes* s, Lanes threshold) {
  // The deviator's eigenvalues d_i sum to 0 with sum d_i^2 = |dev|^2, so d_max <= sqrt(2/3) |dev|.
  // Padded like the exact bound (and by 1e-9 more): below the threshold it proves the exact bound is too.
  const Lanes q = (s[0] + s[4] + s[8]) / 3;
  const Lanes d0 = s[0] - q, d1 = s[4] - q, d2 = s[8] - q;
  const Lanes dev = lanes_sqrt(d0 * d0 + d1 * d1 + d2 * d2 + 2 * (s[1] * s[1] + s[2] * s[2] + s[5] * s[5]));
  const Lanes pad = 2e-9 * (lanes_abs(q) + dev);
  const LaneMask by_deviator = q + std::sqrt(2.0 / 3.0) * dev + pad < threshold;
  // Gershgorin: lambda_max <= max_i (sigma_ii + sum_j |sigma_ij|); its terms are below |q| + dev.
  const Lanes g0 = s[0] + lanes_abs(s[1]) + lanes_abs(s[2]), g1 = s[4] + lanes_abs(s[1]) + lanes_abs(s[5]),
              g2 = s[8] + lanes_abs(s[2]) + lanes_abs(s[5]);
  const LaneMask by_gershgorin = lanes_max(g0, lanes_max(g1, g2)) + pad < threshold;
  // Sylvester: lambda_max < t exactly when A = t I - sigma is positive definite, that is when its
  // leading principal minors are positive. Every entry of A is at most S = |t| + |q| + dev, so a
  // k x k minor is rounded by a few tens of ulps of S^k; one above 1e-13 S^k is positive in exact
  // arithmetic too. With t = threshold - pad this proves what the padded closed form would, without
  // its trigonometry; the closed form answers where a minor is too small to tell.
  const Lanes t = threshold - pad;
  const Lanes S = lanes_abs(t) + lanes_abs(q) + dev, S2 = S * S;
  const Lanes a0 = t - s[0], a1 = t - s[4], a2 = t - s[8];
  const Lanes minor2 = a0 * a1 - s[1] * s[1];
  const Lanes minor3 =
      a0 * (a1 * a2 - s[5] * s[5]) - s[1] * (s[1] * a2 + s[5] * s[2]) - s[2] * (s[1] * s[5] + a1 * s[2]);
  const LaneMask by_sylvester = (a0 > 1e-13 * S) & (minor2 > 1e-13 * S2) & (minor3 > 1e-13 * S2 * S);
  return by_deviator | by_gershgorin | by_sylvester;
}

// The stress pass for tets id[0..3], whose stresses are the lanes sg and volumes `volume`: each tet
// with a finite threshold (the nucleation region) is booked in the cache with
// TetStressCache::compute's energy and norm, and flag[tet] is set to tensile_stress_may_reach.
__attribute__((always_inline)) inline void observe(const StressObserver& o, const model::Material& mat,
                                                   const std::int64_t id[4], const Lanes* sg, Lanes volume) {
  const Lanes threshold = lanes(o.threshold[id[0]], o.threshold[id[1]], o.threshold[id[2]], o.threshold[id[3]]);
  const LaneMask in_region = threshold < std::numeric_limits<double>::infinity();
  if (!(in_region[0] | in_region[1] | in_region[2] | in_region[3])) return;
  const double lambda = mat.lambda, mu = mat.mu;
  Lanes ss = lanes_of(0);
  for (int k = 0; k < 9; ++k) ss += sg[k] * sg[k];
  const Lanes tr = sg[0] + sg[4] + sg[8];
  Lanes energy = volume * (ss - lambda * tr * tr / (3 * lambda + 2 * mu)) / (4 * mu);
  energy = 0 < energy ? energy : lanes_of(0);  // std::max(0.0, energy)
  const Lanes norm = lanes_sqrt(ss);
  const LaneMask below = proven_below(sg, threshold);
  for (int k = 0; k < 4; ++k) {
    if (!in_region[k]) continue;
    TetStressCache::Entry e;
    for (int c = 0; c < 9; ++c) e.stress.s[c] = sg[c][k];
    e.energy = energy[k];
    e.norm = norm[k];
    o.cache->put(id[k], e);
    o.flag[id[k]] = below[k] ? 0 : tensile_stress_may_reach(e.stress, threshold[k]);
  }
}

// The same for one tet from its stress (the scalar tails).
inline void observe_one(const StressObserver& o, const model::Model& m, const double* u, std::int64_t t) {
  if (!(o.threshold[t] < std::numeric_limits<double>::infinity())) return;
  const TetStressCache::Entry e = TetStressCache::compute(m, u, t);
  o.cache->put(t, e);
  o.flag[t] = tensile_stress_may_reach(e.stress, o.threshold[t]);
}

}  // namespace pdsfem::physics::lanes4

// Frozen-displacement energy release of dual boundaries and the gradient update of a break. The
// per-facet term is shared by the single-boundary gather and the whole-mesh sweep so both give the
// same bits.
#include "physics/griffith.h"

#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "physics/vector_lanes.h"

namespace pdsfem::physics {

TetStress tet_stress(const model::Model& m, const double* u, std::int64_t t) {
  const auto& tet = m.tets[t];
  const auto& g = m.grad[t];
  const double* u0 = u + 3 * tet[0];
  double h[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    const double* ua = u + 3 * tet[a + 1];
    const double du[3] = {ua[0] - u0[0], ua[1] - u0[1], ua[2] - u0[2]};
    const double* ga = g.g + 3 * a;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) h[3 * i + j] += du[i] * ga[j];
  }
  const double lambda = m.material.lambda, mu = m.material.mu;
  const double tr = h[0] + h[4] + h[8];
  TetStress out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.s[3 * i + j] = mu * (h[3 * i + j] + h[3 * j + i]);
  for (int i = 0; i < 3; ++i) out.s[4 * i] += lambda * tr;
  return out;
}

namespace {

// The release and opening of local edge e of tet t, given the tet's stress; `edge` is its model
// edge.
// w.s of local edge e of tet t: [u].s_t, the same whichever way the tet orients the edge.
inline double facet_opening(const model::Model& m, std::int64_t t, int e, const double* u) {
  const auto& tet = m.tets[t];
  const double* ua = u + 3 * tet[model::kTetEdges[e][0]];
  const double* ub = u + 3 * tet[model::kTetEdges[e][1]];
  const double w[3] = {ub[0] - ua[0], ub[1] - ua[1], ub[2] - ua[2]};
  const auto& s = m.facet_vector[6 * t + e];
  return w[0] * s[0] + w[1] * s[1] + w[2] * s[2];
}

// a_t n.sigma_t.n of local edge e of tet t for the boundary normal n.
inline double facet_normal_stress_area(const model::Model& m, std::int64_t t, int e, const std::array<double, 3>& n,
                                       const TetStress& st) {
  const double* sg = st.s;
  double nsn = 0;
  for (int i = 0; i < 3; ++i) nsn += n[i] * (sg[3 * i] * n[0] + sg[3 * i + 1] * n[1] + sg[3 * i + 2] * n[2]);
  return m.facet_area[6 * t + e] * nsn;
}

// s_t.sigma_t.s_t of local edge e of tet t: the release's `tension` term, with its bits.
inline double facet_tension(const model::Model& m, std::int64_t t, int e, const TetStress& st) {
  const auto& s = m.facet_vector[6 * t + e];
  const double* sg = st.s;
  double sss = 0;
  for (int i = 0; i < 3; ++i) sss += s[i] * (sg[3 * i] * s[0] + sg[3 * i + 1] * s[1] + sg[3 * i + 2] * s[2]);
  return sss;
}

inline BoundaryRelease facet_release(const model::Model& m, std::int64_t t, int e, std::int32_t edge,
                                     const TetStress& st, const double* u) {
  const auto& tet = m.tets[t];
  const double* ua = u + 3 * tet[model::kTetEdges[e][0]];
  const double* ub = u + 3 * tet[model::kTetEdges[e][1]];
  const double w[3] = {ub[0] - ua[0], ub[1] - ua[1], ub[2] - ua[2]};
  const auto& s = m.facet_vector[6 * t + e];
  const double* sg = st.s;
  double wss = 0;
  for (int i = 0; i < 3; ++i) wss += w[i] * (sg[3 * i] * s[0] + sg[3 * i + 1] * s[1] + sg[3 * i + 2] * s[2]);
  const double ws = facet_opening(m, t, e, u);  // the same bits as boundary_opening's terms
  const double ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  const double ss = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
  // e:C:e = lambda (w.s)^2 + mu (|w|^2 |s|^2 + (w.s)^2) for e = sym(w (x) s).
  const double ece = m.material.lambda * ws * ws + m.material.mu * (ww * ss + ws * ws);
  double nss = 0, ts[3];
  const auto& n = m.edge_normal[edge];
  for (int i = 0; i < 3; ++i) {
    ts[i] = sg[3 * i] * s[0] + sg[3 * i + 1] * s[1] + sg[3 * i + 2] * s[2];
    nss += n[i] * ts[i];
  }
  const double sss = facet_tension(m, t, e, st);
  // n is oriented from the boundary's a to b, s from the tet's local first node: the odd terms.
  const double sign = tet[model::kTetEdges[e][0]] == m.edges[edge][0] ? 1.0 : -1.0;
  const double a = m.facet_area[6 * t + e];
  BoundaryRelease r{wss - ece / (2 * m.grad[t].volume), ws, sss, sign * nss, facet_normal_stress_area(m, t, e, n, st)};
  for (int i = 0; i < 3; ++i) r.traction[i] = sign * ts[i];
  r.stress_area[0] = a * sg[0], r.stress_area[1] = a * sg[4], r.stress_area[2] = a * sg[8];
  r.stress_area[3] = a * sg[5], r.stress_area[4] = a * sg[2], r.stress_area[5] = a * sg[1];
  return r;
}

inline void accumulate(BoundaryRelease& sum, const BoundaryRelease& r) {
  sum.released += r.released;
  sum.opening += r.opening;
  sum.tension += r.tension;
  sum.normal_force += r.normal_force;
  sum.normal_stress_area += r.normal_stress_area;
  for (int i = 0; i < 3; ++i) sum.traction[i] += r.traction[i];
  for (int i = 0; i < 6; ++i) sum.stress_area[i] += r.stress_area[i];
}

void sweep_releases(const model::Model& m, const double* u, BoundaryRelease* out) {
  const std::int64_t edges = static_cast<std::int64_t>(m.edges.size());
#pragma omp for schedule(static)
  for (std::int64_t i = 0; i < edges; ++i) out[i] = BoundaryRelease{};
  // Blocks of one level share no node, hence no edge: no two threads touch one edge at once, and
  // each edge sees its tets in increasing order (levels run in order, a level's tets of one edge
  // lie in one block).
  for (const auto& begins : m.schedule.level_block_begin) {
    const std::int64_t blocks = static_cast<std::int64_t>(begins.size()) - 1;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t b = 0; b < blocks; ++b)
      for (std::int64_t t = begins[b]; t < begins[b + 1]; ++t) {
        const TetStress st = tet_stress(m, u, t);
        for (int e = 0; e < 6; ++e) {
          const std::int32_t edge = m.tet_edge[6 * t + e];
          accumulate(out[edge], facet_release(m, t, e, edge, st, u));
        }
      }
  }
}

}  // namespace

BoundaryRelease boundary_release(const model::Model& m, const double* u, std::int32_t edge) {
  BoundaryRelease sum;
  for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1]; ++k) {
    const std::int64_t slot = m.edge_facets[k];
    const std::int64_t t = slot / 6;
    accumulate(sum, facet_release(m, t, static_cast<int>(slot % 6), edge, tet_stress(m, u, t), u));
  }
  return sum;
}

BoundaryRelease boundary_release(const model::Model& m, const double* u, std::int32_t edge,
                                 const TetStressCache& stresses) {
  BoundaryRelease sum;
  for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1]; ++k) {
    const std::int64_t slot = m.edge_facets[k];
    const std::int64_t t = slot / 6;
    accumulate(sum, facet_release(m, t, static_cast<int>(slot % 6), edge, stresses.at(t), u));
  }
  return sum;
}

double boundary_opening(const model::Model& m, const double* u, std::int32_t edge) {
  double sum = 0;
  for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1]; ++k)
    sum += facet_opening(m, m.edge_facets[k] / 6, static_cast<int>(m.edge_facets[k] % 6), u);
  return sum;
}

int opening_sign(const model::Model& m, const double* u, std::int32_t edge, double facet_norm_sum) {
  const double* ua = u + 3 * m.edges[edge][0];
  const double* ub = u + 3 * m.edges[edge][1];
  const double w[3] = {ub[0] - ua[0], ub[1] - ua[1], ub[2] - ua[2]};  // the facets' own bits
  const auto& n = m.edge_normal[edge];
  const double opening = (w[0] * n[0] + w[1] * n[1] + w[2] * n[2]) * m.edge_projected_area[edge];
  // |w| <= |w_0| + |w_1| + |w_2|; the pad is many times the two sums' rounding.
  const double pad = 1e-12 * (std::abs(w[0]) + std::abs(w[1]) + std::abs(w[2])) * facet_norm_sum;
  // A relative pad holds only above the subnormals (far below any physical jump): leave those to the sum.
  if (!(pad >= std::numeric_limits<double>::min())) return 0;
  return opening > pad ? 1 : opening < -pad ? -1 : 0;
}

double boundary_normal_stress_area(const model::Model& m, std::int32_t edge, const TetStressCache& stresses) {
  double sum = 0;
  for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1]; ++k) {
    const std::int64_t t = m.edge_facets[k] / 6;
    sum += facet_normal_stress_area(m, t, static_cast<int>(m.edge_facets[k] % 6), m.edge_normal[edge], stresses.at(t));
  }
  return sum;
}

bool tet_may_pass_strength(const model::Model& m, std::int64_t t, int e, std::int32_t edge, const TetStress& stress,
                           double strength) {
  const double term = facet_normal_stress_area(m, t, e, m.edge_normal[edge], stress);
  const double needed = strength * m.facet_area[6 * t + e];
  return term >= needed - 1e-9 * (needed + std::abs(term));
}

double boundary_tension(const model::Model& m, std::int32_t edge, const TetStressCache& stresses) {
  double sum = 0;
  for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1]; ++k) {
    const std::int64_t t = m.edge_facets[k] / 6;
    sum += facet_tension(m, t, static_cast<int>(m.edge_facets[k] % 6), stresses.at(t));
  }
  return sum;
}

void want_boundary_tets(const model::Model& m, std::int32_t edge, TetStressCache& stresses) {
  for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1]; ++k)
    stresses.want(m.edge_facets[k] / 6);
}

std::vector<ReleaseBoundTerms> release_bound_terms(const model::Model& m) {
  std::vector<ReleaseBoundTerms> out(m.edges.size(), {0, 0});
  for (std::size_t e = 0; e < m.edges.size(); ++e)
    for (std::int64_t k = m.edge_facet_begin[e]; k < m.edge_facet_begin[e + 1]; ++k) {
      const auto& sv = m.facet_vector[m.edge_facets[k]];
      const double s2 = sv[0] * sv[0] + sv[1] * sv[1] + sv[2] * sv[2];
      out[e].facet_norm_sum += std::sqrt(s2);
      out[e].facet_stiffness_sum += s2 / (2 * m.grad[m.edge_facets[k] / 6].volume);
    }
  return out;
}

double release_upper_bound(const model::Model& m, const double* u, std::int32_t edge, const TetStressCache& stresses,
                           const ReleaseBoundTerms& terms) {
  const double* ua = u + 3 * m.edges[edge][0];
  const double* ub = u + 3 * m.edges[edge][1];
  const double w = std::sqrt((ub[0] - ua[0]) * (ub[0] - ua[0]) + (ub[1] - ua[1]) * (ub[1] - ua[1]) +
                             (ub[2] - ua[2]) * (ub[2] - ua[2]));
  double energy = 0, stress = 0;
  for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1]; ++k) {
    const std::int64_t t = m.edge_facets[k] / 6;
    energy += stresses.energy(t);
    stress = std::max(stress, stresses.stress_norm(t));
  }
  const double magnitude =
      w * (stress * terms.facet_norm_sum + (m.material.lambda + 2 * m.material.mu) * w * terms.facet_stiffness_sum);
  // The release's rounding is a few units of 1e-16 of `magnitude`, the energies' a few of 1e-16 of
  // theirs: pads of 1e-12 and 1e-13 bound both many times over.
  return energy * (1 + 1e-12) + 1e-13 * magnitude;
}

TetStressCache::Entry TetStressCache::entry(const model::Model& m, const double* u, std::int64_t t) {
  const TetStress st = tet_stress(m, u, t);
  Entry e;
  e.pack(st);
  const double* s = st.s;
  double ss = 0;
  for (int i = 0; i < 9; ++i) ss += s[i] * s[i];
  const double tr = s[0] + s[4] + s[8];
  const double lambda = m.material.lambda, mu = m.material.mu;
  // sigma:C^-1:sigma = (|sigma|^2 - lambda tr^2 / (3 lambda + 2 mu)) / (2 mu), >= 0 for mu, lambda > 0.
  e.energy = std::max(0.0, m.grad[t].volume * (ss - lambda * tr * tr / (3 * lambda + 2 * mu)) / (4 * mu));
  e.norm = std::sqrt(ss);
  return e;
}

void TetStressCache::begin_step(std::int64_t tets) {
  if (static_cast<std::int64_t>(stamp_.size()) != tets) {
    stamp_.assign(tets, 0);
    entry_.resize(tets);
  }
  ++generation_;
  wanted_.clear();
}

void TetStressCache::compute_wanted(const model::Model& m, const double* u) {
  const std::int64_t n = static_cast<std::int64_t>(wanted_.size());
  largest_wanted_ = std::max(largest_wanted_, n);
#pragma omp parallel for schedule(static) if (n > 4096 && !omp_in_parallel())
  for (std::int64_t i = 0; i < n; ++i) entry_[wanted_[i]] = entry(m, u, wanted_[i]);
  wanted_.clear();
}

double mode_one_release(const model::Model& m, const BoundaryRelease& r, std::int32_t edge) {
  const double alpha = r.opening / m.edge_projected_area[edge];
  return alpha * r.normal_force - 0.5 * alpha * alpha * m.edge_normal_stiffness[edge];
}

double principal_release(const model::Model& m, const BoundaryRelease& r, std::int32_t edge, const double* u) {
  const double* sa = r.stress_area;
  Eigen::Matrix3d sigma;
  sigma << sa[0], sa[5], sa[4], sa[5], sa[1], sa[3], sa[4], sa[3], sa[2];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(sigma);
  const Eigen::Vector3d dir = eig.eigenvectors().col(2);  // eigenvalues ascend
  const std::int32_t a = m.edges[edge][0], b = m.edges[edge][1];
  double alpha = 0, drive = 0;
  for (int i = 0; i < 3; ++i) alpha += (u[3 * b + i] - u[3 * a + i]) * dir[i], drive += dir[i] * r.traction[i];
  const auto& q = m.edge_opening_stiffness[edge];
  const double x = dir[0], y = dir[1], z = dir[2];
  const double mqm = q[0] * x * x + q[1] * y * y + q[2] * z * z + 2 * (q[3] * y * z + q[4] * x * z + q[5] * x * y);
  return alpha * drive - 0.5 * alpha * alpha * mqm;
}

double largest_principal_bound(const TetStress& st) {
  const double* s = st.s;
  // The largest eigenvalue of the symmetric stress, closed form (trigonometric solution of the
  // characteristic cubic), padded by a relative 1e-9 of the stress scale so that its rounding can
  // never put it below the true value: the filter only skips tets it has proven harmless.
  const double p1 = s[1] * s[1] + s[2] * s[2] + s[5] * s[5];
  const double q = (s[0] + s[4] + s[8]) / 3;
  const double d0 = s[0] - q, d1 = s[4] - q, d2 = s[8] - q;
  const double p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2 * p1;
  const double scale = std::abs(q) + std::sqrt(p2);
  if (p2 <= 1e-30 * scale * scale) return q + 1e-9 * scale;
  const double p = std::sqrt(p2 / 6);
  // det((sigma - q I) / p) / 2, clamped to [-1, 1] against rounding.
  const double b0 = d0 / p, b1 = d1 / p, b2 = d2 / p, o01 = s[1] / p, o02 = s[2] / p, o12 = s[5] / p;
  const double det = b0 * (b1 * b2 - o12 * o12) - o01 * (o01 * b2 - o12 * o02) + o02 * (o01 * o12 - b1 * o02);
  // cos(acos(r) / 3) rises with r, so r's own rounding is bounded from above first: the entries of
  // B are at most sqrt(6) in size, so det(B) / 2 is off by a few 1e-14 at most. acos is
  // ill-conditioned at r = -1 (the two largest eigenvalues nearly equal): there an error of 1e-14 in
  // r moves the root by about 1e-7 p, far past the 1e-9 pad, so the bound must not trust r's bits.
  const double r = std::clamp(0.5 * det + 1e-12, -1.0, 1.0);
  return q + 2 * p * std::cos(std::acos(r) / 3) + 1e-9 * scale;
}

namespace {

using namespace lanes4;  // four tets' values in vector lanes (vector_lanes.h)

// The other side without trigonometry: lambda_max >= e.sigma.e for any unit e, so a diagonal entry
// at the threshold proves that the true largest principal stress, and hence the padded closed form
// above it, reaches it too (the same flag: the diagonal entries are the stress's own bits).
// The filter's answer once the trigonometry-free tests could prove the stress neither below nor
// (by Sylvester's minors) above: the diagonal first, then the closed form (one place for the
// scalar and the four-lane paths).
inline bool reaches_unless_proven_below(const TetStress& st, double threshold) {
  return st.s[0] >= threshold || st.s[4] >= threshold || st.s[8] >= threshold ||
         largest_principal_bound(st) >= threshold;
}

// The nucleation filter's trigonometry-free tests (tensile_stress_may_reach): `below` is set where
// one of them proves the largest principal stress below the threshold, `above` where Sylvester's
// minors prove it above the threshold itself, so that the padded closed form, an upper bound,
// would flag the tet too: the same flags without its trigonometry.
struct Settled {
  LaneMask below, above;
};
__attribute__((always_inline)) inline Settled settled_lanes(const Lanes* s, Lanes threshold) {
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
  // The other way, at the threshold itself: B = threshold I - sigma has a negative eigenvalue, so
  // lambda_max > threshold, where a leading minor is negative after the ones before it were
  // positive (a negative b0 is a diagonal entry above the threshold; below a positive leading
  // block, a negative next minor means one negative eigenvalue, by interlacing). The same margins.
  const Lanes R = lanes_abs(threshold) + lanes_abs(q) + dev, R2 = R * R;
  const Lanes b0 = threshold - s[0], b1 = threshold - s[4], b2 = threshold - s[8];
  const Lanes bminor2 = b0 * b1 - s[1] * s[1];
  const Lanes bminor3 =
      b0 * (b1 * b2 - s[5] * s[5]) - s[1] * (s[1] * b2 + s[5] * s[2]) - s[2] * (s[1] * s[5] + b1 * s[2]);
  const LaneMask first_positive = b0 > 1e-13 * R, second_positive = bminor2 > 1e-13 * R2;
  const LaneMask above = (b0 < -1e-13 * R) | (first_positive & (bminor2 < -1e-13 * R2)) |
                         (first_positive & second_positive & (bminor3 < -1e-13 * R2 * R));
  return {by_deviator | by_gershgorin | by_sylvester, above};
}

}  // namespace

bool tensile_stress_may_reach(const TetStress& st, double threshold) {
  Lanes s[9] = {};
  for (int k = 0; k < 9; ++k) s[k] = lanes_of(st.s[k]);
  const Settled settled = settled_lanes(s, lanes_of(threshold));
  if (settled.below[0]) return false;
  return settled.above[0] || reaches_unless_proven_below(st, threshold);
}

// The shared pass of TetStressCache::book_and_filter over tets[begin, end): four tets a step, each
// lane computing tet_stress, TetStressCache::entry and the filter's cheap tests with the scalar
// arithmetic; a lane those tests cannot settle gets the closed form.
struct StressPass {
  __attribute__((target_clones("avx2", "default"))) static void run(const model::Model& m, const double* u,
                                                                    const std::int64_t* tets, const double* thresholds,
                                                                    std::int64_t begin, std::int64_t end,
                                                                    TetStressCache& cache, std::uint8_t* flags) {
    const double lambda = m.material.lambda, mu = m.material.mu;
    const double energy_divisor = 3 * lambda + 2 * mu, energy_scale = 4 * mu;
    std::int64_t i = begin;
    for (; i + 4 <= end; i += 4) {
      const std::int64_t id[4] = {tets[i], tets[i + 1], tets[i + 2], tets[i + 3]};
      const std::array<std::int32_t, 4>* tet[4] = {&m.tets[id[0]], &m.tets[id[1]], &m.tets[id[2]], &m.tets[id[3]]};
      const model::TetGradient* g[4] = {&m.grad[id[0]], &m.grad[id[1]], &m.grad[id[2]], &m.grad[id[3]]};
      Lanes h[9] = {};
      Lanes u0[3] = {};
      for (int c = 0; c < 3; ++c)
        u0[c] =
            lanes(u[3 * (*tet[0])[0] + c], u[3 * (*tet[1])[0] + c], u[3 * (*tet[2])[0] + c], u[3 * (*tet[3])[0] + c]);
      for (int a = 0; a < 3; ++a) {
        Lanes du[3] = {}, ga[3] = {};
        for (int c = 0; c < 3; ++c) {
          du[c] = lanes(u[3 * (*tet[0])[a + 1] + c], u[3 * (*tet[1])[a + 1] + c], u[3 * (*tet[2])[a + 1] + c],
                        u[3 * (*tet[3])[a + 1] + c]) -
                  u0[c];
          ga[c] = lanes(g[0]->g[3 * a + c], g[1]->g[3 * a + c], g[2]->g[3 * a + c], g[3]->g[3 * a + c]);
        }
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) h[3 * r + c] += du[r] * ga[c];
      }
      const Lanes strain_trace = h[0] + h[4] + h[8];
      Lanes sg[9] = {};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) sg[3 * r + c] = mu * (h[3 * r + c] + h[3 * c + r]);
      for (int r = 0; r < 3; ++r) sg[4 * r] += lambda * strain_trace;
      Lanes ss = lanes_of(0);
      for (int k = 0; k < 9; ++k) ss += sg[k] * sg[k];
      const Lanes tr = sg[0] + sg[4] + sg[8];
      const Lanes volume = lanes(g[0]->volume, g[1]->volume, g[2]->volume, g[3]->volume);
      Lanes energy = volume * (ss - lambda * tr * tr / energy_divisor) / energy_scale;
      energy = 0 < energy ? energy : lanes_of(0);  // std::max(0.0, energy)
      const Lanes norm = lanes_sqrt(ss);
      const Settled settled =
          settled_lanes(sg, lanes(thresholds[i], thresholds[i + 1], thresholds[i + 2], thresholds[i + 3]));
      for (int k = 0; k < 4; ++k) {
        TetStress st;
        for (int c = 0; c < 9; ++c) st.s[c] = sg[c][k];
        TetStressCache::Entry& e = cache.entry_[id[k]];
        e.pack(st);
        e.energy = energy[k];
        e.norm = norm[k];
        cache.stamp_[id[k]] = cache.generation_;
        flags[i + k] = !settled.below[k] && (settled.above[k] || reaches_unless_proven_below(st, thresholds[i + k]));
      }
    }
    for (; i < end; ++i) {
      TetStressCache::Entry& e = cache.entry_[tets[i]];
      e = TetStressCache::entry(m, u, tets[i]);
      cache.stamp_[tets[i]] = cache.generation_;
      flags[i] = tensile_stress_may_reach(e.unpacked(), thresholds[i]);
    }
  }
};

void TetStressCache::book_and_filter(const model::Model& m, const double* u, const std::int64_t* tets,
                                     const double* thresholds, std::int64_t n, std::uint8_t* flags) {
  // Chunks of a multiple of four tets, so a thread count changes no lane's neighbours; below
  // kParallelPassTets a parallel region costs more than it saves.
  constexpr std::int64_t kChunk = 1024, kParallelPassTets = 16 * kChunk;
  const std::int64_t chunks = (n + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static) if (n > kParallelPassTets && !omp_in_parallel())
  for (std::int64_t c = 0; c < chunks; ++c)
    StressPass::run(m, u, tets, thresholds, c * kChunk, std::min(n, (c + 1) * kChunk), *this, flags);
}

void all_boundary_releases(const model::Model& m, const double* u, std::vector<BoundaryRelease>& out) {
  out.resize(m.edges.size());
  if (omp_in_parallel() || m.nodes < 10000) {
    sweep_releases(m, u, out.data());
  } else {
#pragma omp parallel
    sweep_releases(m, u, out.data());
  }
}

std::array<double, 3> boundary_normal(const model::Model& m, std::int32_t edge) { return m.edge_normal[edge]; }

void set_broken_tet_gradient(model::Model& m, const std::vector<std::uint8_t>& broken, std::int64_t t) {
  bool any = false;
  for (int e = 0; e < 6; ++e) any = any || broken[m.tet_edge[6 * t + e]];
  if (!any) {
    // Back to the corners' gradient, as build_model made it (keeps the volume's bits too).
    std::array<std::array<double, 3>, 4> p;
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < 3; ++i) p[k][i] = m.position[3 * m.tets[t][k] + i];
    m.grad[t] = model::tet_gradient(p);
    return;
  }
  double sum[4][3] = {};  // sum over intact edges (a, c) of s_ac, oriented from a
  for (int e = 0; e < 6; ++e) {
    if (broken[m.tet_edge[6 * t + e]]) continue;
    const int a = model::kTetEdges[e][0], c = model::kTetEdges[e][1];
    const auto& s = m.facet_vector[6 * t + e];
    for (int i = 0; i < 3; ++i) sum[a][i] += s[i], sum[c][i] -= s[i];
  }
  const double inv_v = 1.0 / m.grad[t].volume;
  for (int a = 1; a < 4; ++a)
    for (int i = 0; i < 3; ++i) m.grad[t].g[3 * (a - 1) + i] = -inv_v * sum[a][i];
}

void apply_broken_set(model::Model& m, const std::vector<std::uint8_t>& broken) {
  const std::int64_t tets = static_cast<std::int64_t>(m.tets.size());
  for (std::int64_t t = 0; t < tets; ++t) {
    bool any = false;
    for (int e = 0; e < 6; ++e) any = any || broken[m.tet_edge[6 * t + e]];
    if (any) set_broken_tet_gradient(m, broken, t);
  }
}

}  // namespace pdsfem::physics

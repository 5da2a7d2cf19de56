// The Griffith energy criterion on dual boundaries (pdsfem-notes.md section 2): the strain energy a
// boundary releases when it breaks with the displacements frozen, and the gradient update of a break.
//
// Sign conventions. Boundary (a, b) is the model edge with a < b; [u] = u_b - u_a; S = sum over the
// tets around the edge of the facet area vectors, oriented from a to b; n = S / |S|. Breaking the
// boundary changes, in every tet t around it, grad N_a by +s_t / V_t and grad N_b by -s_t / V_t, so
// the tet's displacement gradient loses [u] (x) s_t / V_t and its strain energy drops by
//   dW_t = [u].sigma_t.s_t - e_t:C:e_t / (2 V_t),  e_t = sym([u] (x) s_t)
// exactly (sigma_t the stress before the break). Both terms are unchanged when a and b swap, so a
// tet's local edge orientation does not matter. Two compression tests (FractureSettings): the
// opening [u].S (a boundary whose particles do not move apart along its normal never breaks, so
// every broken boundary is born open for the crack-face collisions), and the normal stress
// T = sum over the tets of s_t.sigma_t.s_t (a boundary the stress presses shut never breaks: under
// the sphere the shear alone would release far more than G_c A, a mode the closed faces of a real
// crack resist by contact).
#pragma once

#include <cstdint>
#include <vector>

#include "model/model.h"

namespace pdsfem::physics {

// Sums over the tets around one boundary. With alpha = [u].n = opening / |S| the opening-mode
// release (the release of the jump alpha n alone) is
//   dW_I = alpha normal_force - alpha^2 k_n / 2   (mode_one_release below),
// and the normal stress averaged over the tets round the boundary is normal_stress_area / A.
struct BoundaryRelease {
  double released = 0;             // J, strain energy released by breaking the boundary at frozen u
  double opening = 0;              // m^3, [u].S: positive when the two particles move apart
  double tension = 0;              // N m^2, sum of s_t.sigma_t.s_t: positive when the normal stress is tensile
  double normal_force = 0;         // N, sum of n.sigma_t.s_t (n the boundary's normal, s_t from a to b)
  double normal_stress_area = 0;   // N, sum of a_t n.sigma_t.n (a_t the facet's area)
  double traction[3] = {0, 0, 0};  // N, sum of sigma_t.s_t (s_t from a to b)
  double stress_area[6] = {0, 0, 0, 0, 0, 0};  // N m^0: sum of a_t sigma_t (xx, yy, zz, yz, xz, xy), Pa m^2
};

// dW_I of a boundary (J): the strain energy that breaking it releases when only the normal part of
// [u] is let go. Both it and the whole release are at most the strain energy of its tets.
double mode_one_release(const model::Model& m, const BoundaryRelease& r, std::int32_t edge);

// The release of the jump's part along the largest principal direction m of the boundary's
// averaged stress, ([u].m) m: the opening that the tensile stress drives, whatever the tilt of
// the boundary itself (a planar crack through a lattice breaks boundaries tilted to its plane).
double principal_release(const model::Model& m, const BoundaryRelease& r, std::int32_t edge, const double* u);

// Stress of one tet at displacements u (Pa, row-major 3 x 3, exactly symmetric).
struct TetStress {
  double s[9];
};
TetStress tet_stress(const model::Model& m, const double* u, std::int64_t t);

// The stresses the fracture stage reads in one step, each tet's computed once: a boundary shares
// its tets with about 30 others, and the candidates of a step share most of theirs. Each step
// (begin_step) forgets the last; `book_and_filter` computes a list of tets now (the step's shared
// pass), `want` books a tet for later (serial), `compute_wanted` computes the booked ones (in
// parallel), `refresh` recomputes a booked tet whose gradient a break has changed. The values are
// tet_stress's, so every release computed from them has the same bits as without. Entries are
// indexed by tet id (not listed), so the step's shared pass over the nucleation region (fracture.h)
// and the candidates read one array with no indirection.
class TetStressCache {
 public:
  void begin_step(std::int64_t tets);
  void want(std::int64_t t) {
    if (stamp_[t] == generation_) return;
    stamp_[t] = generation_;
    wanted_.push_back(t);
  }
  // The step's shared pass: books every tet of tets[0, n) (distinct) and sets flags[i] to
  // tensile_stress_may_reach(stress of tets[i], thresholds[i]), four tets at a time in vector
  // lanes, each lane with the scalar arithmetic (the same bits as `want` and `compute_wanted`).
  void book_and_filter(const model::Model& m, const double* u, const std::int64_t* tets, const double* thresholds,
                       std::int64_t n, std::uint8_t* flags);
  bool has(std::int64_t t) const { return stamp_[t] == generation_; }
  void compute_wanted(const model::Model& m, const double* u);
  // The most tets one compute_wanted call has computed since the cache was made (for the tests
  // that must see its parallel path).
  std::int64_t largest_wanted_batch() const { return largest_wanted_; }
  void refresh(const model::Model& m, const double* u, std::int64_t t) {
    if (has(t)) entry_[t] = entry(m, u, t);
  }
  TetStress at(std::int64_t t) const { return entry_[t].unpacked(); }
  // A hint to the cache (no effect on any value): a tet's entry is read soon.
  void prefetch(std::int64_t t) const {
    const char* e = reinterpret_cast<const char*>(&entry_[t]);
    __builtin_prefetch(e);
  }
  // The tet's strain energy V sigma:C^-1:sigma / 2 (J) and |sigma| (Frobenius, Pa).
  double energy(std::int64_t t) const { return entry_[t].energy; }
  double stress_norm(std::int64_t t) const { return entry_[t].norm; }

 private:
  // One cache line a tet: the stress is symmetric bit for bit (mu (H_ij + H_ji), the trace on the
  // diagonal), so its six distinct components give back tet_stress's nine exactly, in 24 bytes a
  // tet less (docs/fracture.md section 29: the same speed, less memory).
  struct alignas(64) Entry {
    double s[6];  // s00, s11, s22, s12, s02, s01
    double energy, norm;
    void pack(const TetStress& st) {
      s[0] = st.s[0], s[1] = st.s[4], s[2] = st.s[8], s[3] = st.s[5], s[4] = st.s[2], s[5] = st.s[1];
    }
    TetStress unpacked() const { return {{s[0], s[5], s[4], s[5], s[1], s[3], s[4], s[3], s[2]}}; }
  };
  static_assert(sizeof(Entry) == 64);
  static Entry entry(const model::Model& m, const double* u, std::int64_t t);
  friend struct StressPass;
  std::uint64_t generation_ = 0;
  std::vector<std::uint64_t> stamp_;  // per tet: the generation that booked it
  std::vector<Entry> entry_;          // per tet, valid where booked this generation
  std::vector<std::int64_t> wanted_;  // booked but not yet computed
  std::int64_t largest_wanted_ = 0;
};

// Release of one boundary: the tets around the edge, in the model's CSR order (increasing tet).
BoundaryRelease boundary_release(const model::Model& m, const double* u, std::int32_t edge);
// The same from the cached stresses of its tets (all booked and computed).
BoundaryRelease boundary_release(const model::Model& m, const double* u, std::int32_t edge,
                                 const TetStressCache& stresses);
// An upper bound (J) of boundary_release(...).released as computed, rounding included: breaking a
// boundary at frozen displacements leaves each of its tets with strain energy >= 0, so it releases
// at most the sum of their energies, plus a pad for the rounding of the release's own terms (each
// at most |[u]| |s_t| (|sigma_t| + (lambda + 2 mu) |[u]| |s_t| / (2 V_t))). Far cheaper than the
// release: a boundary whose bound is below G_c A cannot pass, whatever the release mode. `terms`
// holds each edge's sums of |s_t| and |s_t|^2 / (2 V_t) over its tets (release_bound_terms).
struct ReleaseBoundTerms {
  double facet_norm_sum;       // m^2
  double facet_stiffness_sum;  // m, sum of |s_t|^2 / (2 V_t)
};
std::vector<ReleaseBoundTerms> release_bound_terms(const model::Model& m);
double release_upper_bound(const model::Model& m, const double* u, std::int32_t edge, const TetStressCache& stresses,
                           const ReleaseBoundTerms& terms);
// Two terms of boundary_release(m, u, edge, stresses) alone, with the same bits (the same
// per-tet arithmetic, summed in the same order), for the criterion's cheap rejections: the opening
// [u].S, the sum of a_t n.sigma_t.n, and (below) the tension.
double boundary_opening(const model::Model& m, const double* u, std::int32_t edge);
// The sign of boundary_opening(m, u, edge) as computed, from the edge's two nodes alone: the sum
// over its facets is [u].S, and S = n |S| (edge_normal, edge_projected_area). The two differ by
// rounding, a few tens of ulps of |[u]| sum_t |s_t| (`facet_norm_sum`, release_bound_terms); +1 or
// -1 where [u].n |S| lies beyond 1e-12 of that, so that the sum has that sign too; 0 where only
// the sum can tell.
int opening_sign(const model::Model& m, const double* u, std::int32_t edge, double facet_norm_sum);
double boundary_normal_stress_area(const model::Model& m, std::int32_t edge, const TetStressCache& stresses);
// Whether tet t alone could let `edge` (its local edge e) pass the strength test
// boundary_normal_stress_area(edge) >= strength A: false only where the tet's own term a_t n.sigma_t.n
// (the sum's term, with its bits) lies below strength a_t by more than a pad of 1e-9 of
// strength a_t + |term|. A sum of terms with a_t > 0 and A = sum_t a_t reaches strength A only if
// one term reaches strength a_t; the pads exceed the sum's rounding (at most (n - 1) x 1.1e-16 of
// sum_t |term_t| for n tets) and A's many times over, so a boundary that every tet refuses fails
// the test too.
bool tet_may_pass_strength(const model::Model& m, std::int64_t t, int e, std::int32_t edge, const TetStress& stress,
                           double strength);
// The release's `tension`, sum of s_t.sigma_t.s_t, with its bits.
double boundary_tension(const model::Model& m, std::int32_t edge, const TetStressCache& stresses);
// Books every tet around the edge.
void want_boundary_tets(const model::Model& m, std::int32_t edge, TetStressCache& stresses);

// Release of every boundary (intact or not) into out[edge]: one sweep over the tets in the block
// schedule, accumulating each edge's tets in increasing tet order, so the values equal
// boundary_release's bit for bit and do not depend on the thread count.
void all_boundary_releases(const model::Model& m, const double* u, std::vector<BoundaryRelease>& out);

// Whether the largest principal value of a tet's stress may reach `threshold`: false only where an
// upper bound proves it below. The normal stress averaged over the tets round a boundary,
// sum_t a_t n.sigma_t.n / A, never exceeds the largest of them, so tets below a strength cannot
// start a crack (the nucleation filter). Trigonometry-free tests settle most tets: below, the bounds
// mean + sqrt(2/3) |deviator| and Gershgorin and Sylvester's minors of (threshold - pad) I - sigma;
// above, a diagonal entry at the threshold or a negative leading minor of threshold I - sigma. The
// rest get the closed-form eigenvalue, padded against rounding. Every "below" is an upper bound and
// every "above" a proof, so the filter stays exact (the same breaks); the
// closed form alone can answer differently where it is ill-conditioned (two equal largest
// eigenvalues: it overshoots by ~1e-8 of the stress), which changes only the flagged-tet count.
bool tensile_stress_may_reach(const TetStress& stress, double threshold);
// The closed form behind it: the largest principal stress from the characteristic cubic, padded so
// that it is never below the true value. tensile_stress_may_reach flags a tet only where this bound
// reaches the threshold (its proofs of "above", a diagonal entry or a Sylvester minor, show the true
// value above it), and skips some that the bound's overshoot would flag.
double largest_principal_bound(const TetStress& stress);

// Unit normal n = S / |S| of a boundary (reference configuration), oriented from a to b.
std::array<double, 3> boundary_normal(const model::Model& m, std::int32_t edge);

// Sets grad[tet] from the facet vectors and the broken flags alone: grad N_a = -(1/V) sum over the
// intact edges (a, c) of the tet of s_ac. The result depends on the broken set, not on the order of
// the breaks, so a resumed run rebuilds the same bits. A tet with no broken edge keeps the gradient
// of its corners (build_model's), which this formula reproduces to round-off.
void set_broken_tet_gradient(model::Model& m, const std::vector<std::uint8_t>& broken, std::int64_t tet);

// Applies a whole broken set to a freshly built model (resume): every tet around a broken edge.
void apply_broken_set(model::Model& m, const std::vector<std::uint8_t>& broken);

}  // namespace pdsfem::physics

// A guaranteed upper bound of the assembled omega_max, tight enough to take dt from.
//
// For any split of every node's lumped mass among its tets (M = sum_t M_t, each M_t diagonal and
// positive), the Rayleigh quotient of the assembled operator is a mediant of the tets' ones, so
//     lambda_max(M^-1 K) <= max_t lambda_max(M_t^-1 K_t)          (Irons' element bound).
// The engine used the split rho V / 4, which on the study's graded meshes overestimates the
// assembled omega_max 2.2-3.4x: a sliver or a small tet beside large ones gets a quarter of its
// own small volume's mass, whatever its neighbours carry. Balancing the split (more mass to the
// stiff tets, taken from the slack ones) brings the bound to 1.25-1.33x the assembled one
// (docs/stability.md). The bound is a bound for every split, so the balancing needs no proof of
// optimality; only the final evaluation must be exact, and it is (with a pad for rounding).
//
// Breaks change tets' gradients, and with the split fixed a broken tet's eigenvalue can rise
// (rigid rotations of a broken tet strain it). So the split is kept, and every tet a break changes
// is checked again (`tet_eigenvalue`), with the closure springs of its broken edges as part of its
// element when closed faces carry compression: the run stays provably stable or stops saying why.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "model/model.h"

namespace pdsfem::integrate {

// The largest eigenvalue of a symmetric positive semi-definite 6 x 6 matrix g (column-major), from
// an upper bound `above` of it, by Laguerre's method (mass_split_bound.cpp says why), or by the
// eigensolver where `above` is not above it; what the balancing rounds after the first use.
double top_eigenvalue_from_above(const std::array<double, 36>& g, double above);

class MassSplitBound {
 public:
  // Balances the split over `iterations` rounds; 0 keeps the stiffness-weighted start.
  static constexpr int kRounds = 12;  // the engine's
  // The revision of what `balanced` computes, part of the mass-split cache's key
  // (io/mass_split_cache.h): raise it with any change to the balancing that can change its bits.
  static constexpr int kRevision = 1;
  static MassSplitBound balanced(const model::Model& m, int iterations = kRounds);

  double omega_max() const { return omega_max_; }  // rad/s, of the model as given to `balanced`
  std::int64_t tet() const { return tet_; }        // the tet that sets it

  // An upper bound of lambda_max(M_t^-1 K_t) (rad^2/s^2) for tet t as the model stands now: its
  // gradient, and when `broken` is given the closure spring k_t n n^T of each of its broken edges
  // (the share of k_n that lies in t, as if its faces were closed). `cheap`: the trace of the
  // element's operator, which bounds its largest eigenvalue and needs no eigensolver.
  double tet_eigenvalue(const model::Model& m, std::int64_t t, const std::vector<std::uint8_t>* broken,
                        bool cheap = false) const;

  // Whether tet_eigenvalue(m, t, broken) is below x, proven without the eigensolver (a Cholesky
  // factorisation; false where it does not prove it).
  bool tet_eigenvalue_below(const model::Model& m, std::int64_t t, const std::vector<std::uint8_t>* broken,
                            double x) const;

  // The largest tet_eigenvalue over `tets` (every tet of m where null), and the first tet that
  // reaches it in the order of decreasing trace (then of id): what eigensolving them all would
  // give, bit for bit, with eigensolves only where the trace and a certificate leave it open.
  struct Largest {
    double lambda = 0;
    std::int64_t tet = -1;
  };
  Largest largest(const model::Model& m, const std::vector<std::int64_t>* tets,
                  const std::vector<std::uint8_t>* broken) const;

  // The mass given to local node a of tet t (kg); per node they sum to at most its mass.
  double share(std::int64_t t, int a) const { return share_[4 * t + a]; }

  // What a stored bound is made of (io/mass_split_cache.h), and a bound remade from it.
  const std::vector<float>& shares() const { return share_; }
  const std::array<double, 36>& stiffness_root() const { return d_half_; }  // D^1/2
  // Whether every node's shares sum to at most its mass (the split is a split of m), and the exact
  // evaluation of this split over m's tets (balanced's last step: its omega_max, and its tet).
  bool split_fits(const model::Model& m) const;
  double evaluated(const model::Model& m);
  static MassSplitBound from_parts(std::vector<float> shares, const std::array<double, 36>& d_half, double omega_max,
                                   std::int64_t tet) {
    MassSplitBound b;
    b.share_ = std::move(shares);
    b.d_half_ = d_half;
    b.omega_max_ = omega_max;
    b.tet_ = tet;
    return b;
  }

 private:
  std::vector<float> share_;         // 4 per tet, rounded toward zero so the split never exceeds a node's mass
  std::array<double, 36> d_half_{};  // D^1/2 of the material (column-major 6 x 6)
  double omega_max_ = 0;
  std::int64_t tet_ = -1;
};

}  // namespace pdsfem::integrate

// The balanced mass split. The element operator of tet t with node masses w_a is
//     M_t^-1/2 K_t M_t^-1/2,  K_t = V B^T D B,
// whose nonzero eigenvalues are those of the small matrix G = C W^-1 C^T, C = sqrt(V) D^1/2 B
// (6 x 12; one more row sqrt(k) (n on one end, -n on the other) per closure spring). G is at most
// 12 x 12, so each tet costs one small eigensolve.
//
// Balancing: each round computes every tet's largest eigenvalue with the current shares and moves
// each node's mass toward its tets in proportion to share * lambda_t (a multiplicative update whose
// fixed points equalise the eigenvalues of the tets that share a node). On the meshes measured, 12
// rounds come within 0.6% of 36 and of 200 (docs/stability.md); a stronger exponent (1.5) diverges on
// graded meshes, and so does tracking lambda between eigensolves by its top eigenvector. Skipping
// the tets with slack does not pay either: balancing raises every tet toward the largest value.
// The first round takes each tet's eigenvalue from the eigensolver, about 1.4 us a tet on one core
// (0.3 s on the 235k tets of a Table 2 mesh); the later ones by Laguerre's method from the bound the
// previous round gives (top_eigenvalue_from_above), which costs about half, and agrees with the
// eigensolver to within rounding: the shares, rounded to floats, came out the same bit for bit on
// every mesh checked (docs/stability.md), so dt and the runs did too. Stopping once a round gains
// under 0.5% would halve the set-up again for a 0.6% looser bound, and is not done so that the runs
// of docs/report (made with 12 rounds) stay reproducible bit for bit.
#include "integrate/mass_split_bound.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "integrate/element_operator.h"

namespace pdsfem::integrate {
namespace {

using Mat6 = Voigt6;
using Mat612 = VoigtB;

// Relative pad on every exact eigenvalue: the eigensolver's backward error is a few ulps of the
// matrix norm, which for these PSD matrices is the largest eigenvalue.
constexpr double kEigenPad = 1e-10;

Mat6 d_half(const model::Material& mat) {
  return Eigen::SelfAdjointEigenSolver<Mat6>(voigt_stiffness(mat)).operatorSqrt();
}

// C = sqrt(V) D^1/2 B of a tet.
Mat612 element_rows(const model::TetGradient& tg, const Mat6& dh) { return std::sqrt(tg.volume) * dh * voigt_b(tg); }

// G = C W^-1 C^T for node masses w.
Mat6 element_gram(const Mat612& c, const double* w) {
  Mat6 g = Mat6::Zero();
  for (int a = 0; a < 4; ++a) {
    const auto ca = c.middleCols<3>(3 * a);
    g.noalias() += (ca * ca.transpose()) / w[a];
  }
  return g;
}

// The largest eigenvalue of the symmetric positive semi-definite G, from an upper bound `above` of
// it: Laguerre's method on p(x) = det(x I - G), whose roots are all real, so that from the right of
// the largest root it decreases monotonically to that root, cubically for a simple one, and takes
// a few steps even from far above (Newton, tried first, crawled there). With A = x I - G = L L^T
// (a Cholesky factorisation, which exists exactly while x > lambda_max) and Y = L^-1:
// p'/p = tr(A^-1) = |Y|_F^2 and -(p'/p)' = tr(A^-2) = |Y^T Y|_F^2. The iteration stops when its
// step is below a few ulps of x or the factorisation fails (x is then within rounding of
// lambda_max), returning the last x. Within about 1e-15 of the eigensolver's value at a fraction of
// its cost: it serves the balancing rounds, whose values only weight the next split (the bound
// itself is evaluated by the eigensolver, tet_eigenvalue).
double laguerre_top(const Mat6& g, double above) {
  constexpr int n = 6;
  double x = above;
  for (int iteration = 0; iteration < 50; ++iteration) {
    double l[n][n];
    for (int j = 0; j < n; ++j) {
      double d = x - g(j, j);
      for (int k = 0; k < j; ++k) d -= l[j][k] * l[j][k];
      // x is at lambda_max within rounding; on the first step, `above` was not above it (NaN:
      // the caller falls back to the eigensolver).
      if (!(d > 0)) return iteration == 0 ? std::numeric_limits<double>::quiet_NaN() : x;
      l[j][j] = std::sqrt(d);
      for (int i = j + 1; i < n; ++i) {
        double v = -g(i, j);
        for (int k = 0; k < j; ++k) v -= l[i][k] * l[j][k];
        l[i][j] = v / l[j][j];
      }
    }
    double y[n][n] = {};  // L^-1, lower triangular, column by column (forward substitution)
    for (int c = 0; c < n; ++c)
      for (int i = c; i < n; ++i) {
        double v = i == c ? 1.0 : 0.0;
        for (int k = c; k < i; ++k) v -= l[i][k] * y[k][c];
        y[i][c] = v / l[i][i];
      }
    double g1 = 0, h = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) g1 += y[i][j] * y[i][j];
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        double a = 0;  // (Y^T Y)_ij
        for (int k = std::max(i, j); k < n; ++k) a += y[k][i] * y[k][j];
        h += a * a;
      }
    const double step = n / (g1 + std::sqrt(std::max(0.0, (n - 1) * (n * h - g1 * g1))));
    if (!(step > 4e-16 * x)) return x;
    x -= step;
  }
  return x;
}

// The eigensolver's largest eigenvalue of G.
double eigensolver_top(const Mat6& g) {
  return Eigen::SelfAdjointEigenSolver<Mat6>(g, Eigen::EigenvaluesOnly).eigenvalues()(5);
}

// Laguerre from `above`, or the eigensolver where `above` turns out not to bound it.
double largest_eigenvalue(const Mat6& g, double above) {
  const double x = laguerre_top(g, above);
  return std::isnan(x) ? eigensolver_top(g) : x;
}

// C (the element's six rows, then one per closure spring) and W^-1 of tet t with the split `share`
// (4 a tet): what G = C W^-1 C^T and its trace are made of, at most 12 x 12 and off the heap.
struct ElementRows {
  Eigen::Matrix<double, 12, 12> c;
  int rows = 6;
  double inv_w[12];
};

ElementRows tet_rows(const model::Model& m, std::int64_t t, const std::vector<std::uint8_t>* broken, const float* share,
                     const std::array<double, 36>& d_half) {
  ElementRows r;
  r.c.setZero();
  r.c.topRows<6>() = element_rows(m.grad[t], Eigen::Map<const Mat6>(d_half.data()));
  if (broken) {
    const double lam = m.material.lambda, mu = m.material.mu, v = m.grad[t].volume;
    for (int e = 0; e < 6; ++e) {
      const std::int32_t edge = m.tet_edge[6 * t + e];
      if (!(*broken)[edge]) continue;
      const auto& n = m.edge_normal[edge];
      const auto& s = m.facet_vector[6 * t + e];
      const double ns = n[0] * s[0] + n[1] * s[1] + n[2] * s[2];
      const double k = (lam * ns * ns + mu * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + ns * ns)) / v;
      const double root = std::sqrt(k);
      const int p = model::kTetEdges[e][0], q = model::kTetEdges[e][1];
      for (int i = 0; i < 3; ++i) r.c(r.rows, 3 * q + i) = root * n[i], r.c(r.rows, 3 * p + i) = -root * n[i];
      ++r.rows;
    }
  }
  for (int a = 0; a < 4; ++a)
    for (int i = 0; i < 3; ++i) r.inv_w[3 * a + i] = 1.0 / static_cast<double>(share[4 * t + a]);
  return r;
}

// tr(C W^-1 C^T) = sum over the dofs of |column|^2 / w.
double gram_trace(const ElementRows& r) {
  double sum = 0;
  for (int j = 0; j < 12; ++j) sum += r.c.topRows(r.rows).col(j).squaredNorm() * r.inv_w[j];
  return sum;
}

using Gram = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 12>;
Gram gram(const ElementRows& r) {
  const auto cr = r.c.topRows(r.rows);
  return cr * Eigen::Map<const Eigen::Matrix<double, 12, 1>>(r.inv_w).asDiagonal() * cr.transpose();
}

// A value the search below can order: NaN (a degenerate tet, a zero share) becomes +inf, so that
// it sets the bound and fails the run rather than being passed over by every comparison.
double orderable(double lambda) { return std::isnan(lambda) ? std::numeric_limits<double>::infinity() : lambda; }

// A share stored as a float no larger than x (1e-12 below it first, so that the doubles' rounding in
// the per-node sum cannot carry a node's split above its mass).
float toward_zero(double x) {
  x *= 1 - 1e-12;
  float f = static_cast<float>(x);
  return static_cast<double>(f) > x ? std::nextafter(f, 0.0f) : f;
}

}  // namespace

double top_eigenvalue_from_above(const std::array<double, 36>& g, double above) {
  return largest_eigenvalue(Eigen::Map<const Mat6>(g.data()), above);
}

MassSplitBound MassSplitBound::balanced(const model::Model& m, int iterations) {
  const Mat6 dh = d_half(m.material);
  const std::int64_t nt = static_cast<std::int64_t>(m.tets.size());
  std::vector<double> w(4 * nt), weight(4 * nt), lambda(nt), total(m.nodes);
  // Shares in proportion to `weight`, node by node (serial: the same bits for any thread count).
  auto split = [&] {
    std::fill(total.begin(), total.end(), 0.0);
    for (std::int64_t t = 0; t < nt; ++t)
      for (int a = 0; a < 4; ++a) total[m.tets[t][a]] += weight[4 * t + a];
    for (std::int64_t t = 0; t < nt; ++t)
      for (int a = 0; a < 4; ++a) {
        const std::int32_t n = m.tets[t][a];
        w[4 * t + a] = m.mass[n] * (weight[4 * t + a] / total[n]);
      }
  };
  // Start: each node's mass in proportion to the trace of its diagonal block in each tet.
#pragma omp parallel for schedule(static)
  for (std::int64_t t = 0; t < nt; ++t) {
    const Mat612 c = element_rows(m.grad[t], dh);
    for (int a = 0; a < 4; ++a) weight[4 * t + a] = c.middleCols<3>(3 * a).squaredNorm();
  }
  split();
  // The previous round's shares: G with the new shares is at most max_a(old_a / new_a) times G
  // with the old ones, so that factor times the old value bounds the new one from above.
  std::vector<double> w_old;
  for (int it = 0; it < iterations; ++it) {
#pragma omp parallel for schedule(static)
    for (std::int64_t t = 0; t < nt; ++t) {
      const Mat6 g = element_gram(element_rows(m.grad[t], dh), &w[4 * t]);
      if (it == 0) {
        lambda[t] = eigensolver_top(g);
      } else {
        double ratio = 0;
        for (int a = 0; a < 4; ++a) ratio = std::max(ratio, w_old[4 * t + a] / w[4 * t + a]);
        lambda[t] = largest_eigenvalue(g, lambda[t] * ratio * (1 + 1e-9));
      }
    }
    for (std::int64_t t = 0; t < nt; ++t)
      for (int a = 0; a < 4; ++a) weight[4 * t + a] = w[4 * t + a] * lambda[t];
    w_old = w;
    split();
  }
  MassSplitBound out;
  Eigen::Map<Mat6>(out.d_half_.data()) = dh;
  out.share_.resize(4 * nt);
  for (std::int64_t i = 0; i < 4 * nt; ++i) out.share_[i] = toward_zero(w[i]);
  out.omega_max_ = out.evaluated(m);
  return out;
}

double MassSplitBound::evaluated(const model::Model& m) {
  // The bound itself, exact on the stored (rounded) shares.
  const Largest top = largest(m, nullptr, nullptr);
  tet_ = top.tet;
  return std::sqrt(top.lambda);
}

// The serial search this replaces took the tets in the order of their traces and eigensolved each
// until a trace fell below the best value so far; after the balancing, which brings every tet's
// value near the largest, that meant an eigensolve for nearly every tet (2.2 s of a 1.06 M-tet
// set-up, on one core whatever the thread count). Here a few tets at the head of that order give
// a first value, every tet whose trace is above it must be shown below it by a Cholesky
// certificate or be eigensolved, all in parallel, and a serial pass over the eigensolved ones in
// the same order takes the largest and the first that reaches it. Any tet left out has a value
// below (certified) or at most (trace) the first value, and comes after the tets that give it, so
// the value and the tet are those of the serial search, bit for bit.
MassSplitBound::Largest MassSplitBound::largest(const model::Model& m, const std::vector<std::int64_t>* tets,
                                                const std::vector<std::uint8_t>* broken) const {
  constexpr std::int64_t kHead = 16;  // eigensolved first, to give the certificates their value
  const std::int64_t n = tets ? static_cast<std::int64_t>(tets->size()) : static_cast<std::int64_t>(m.tets.size());
  auto tet_at = [&](std::int64_t i) { return tets ? (*tets)[i] : i; };
  std::vector<double> trace(n), exact(n, -1.0);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) trace[i] = orderable(tet_eigenvalue(m, tet_at(i), broken, true));
  std::vector<std::int64_t> order(n);
  for (std::int64_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::int64_t a, std::int64_t b) {
    return trace[a] != trace[b] ? trace[a] > trace[b] : tet_at(a) < tet_at(b);
  });
  double first = 0;
  const std::int64_t head = std::min(kHead, n);
  for (std::int64_t k = 0; k < head; ++k) {
    const std::int64_t i = order[k];
    exact[i] = orderable(tet_eigenvalue(m, tet_at(i), broken));
    first = std::max(first, exact[i]);
  }
  // The tets whose trace does not settle them: a prefix of the order.
  const std::int64_t open =
      std::partition_point(order.begin() + head, order.end(), [&](std::int64_t i) { return trace[i] > first; }) -
      order.begin();
#pragma omp parallel for schedule(dynamic, 1024)
  for (std::int64_t k = head; k < open; ++k) {
    const std::int64_t i = order[k], t = tet_at(i);
    if (!tet_eigenvalue_below(m, t, broken, first)) exact[i] = orderable(tet_eigenvalue(m, t, broken));
  }
  Largest out;
  for (std::int64_t k = 0; k < open; ++k) {
    const std::int64_t i = order[k];
    if (exact[i] > out.lambda) out.lambda = exact[i], out.tet = tet_at(i);
  }
  return out;
}

bool MassSplitBound::split_fits(const model::Model& m) const {
  if (share_.size() != 4 * m.tets.size()) return false;
  std::vector<double> total(m.nodes, 0.0);
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (int a = 0; a < 4; ++a) {
      const double w = share_[4 * t + a];
      if (!(w >= 0)) return false;
      total[m.tets[t][a]] += w;
    }
  for (std::int64_t n = 0; n < m.nodes; ++n)
    if (!(total[n] <= m.mass[n])) return false;
  return true;
}

double MassSplitBound::tet_eigenvalue(const model::Model& m, std::int64_t t, const std::vector<std::uint8_t>* broken,
                                      bool cheap) const {
  const ElementRows r = tet_rows(m, t, broken, share_.data(), d_half_);
  if (cheap) return gram_trace(r) * (1 + kEigenPad);
  const Gram g = gram(r);
  return Eigen::SelfAdjointEigenSolver<Gram>(g, Eigen::EigenvaluesOnly).eigenvalues()(g.rows() - 1) * (1 + kEigenPad);
}

// tet_eigenvalue is (1 + pad) times the eigensolver's largest eigenvalue of G, which is within a
// few ulps of G's largest eigenvalue lambda. If the Cholesky factorisation of y I - G completes in
// floating point, y I - G + E is positive definite with |E|_2 <= about 2 n^2 u y (Demmel's bound
// on the backward error, |E| <= gamma_{n+1} |L| |L^T|, with the diagonal of L L^T at most y), so
// lambda < y (1 + 1e-13) for n <= 12. With y 1e-9 below x / (1 + pad) that margin swamps both
// roundings, and tet_eigenvalue is below x.
bool MassSplitBound::tet_eigenvalue_below(const model::Model& m, std::int64_t t,
                                          const std::vector<std::uint8_t>* broken, double x) const {
  const double y = x / (1 + kEigenPad) * (1 - 1e-9);
  Gram a = -gram(tet_rows(m, t, broken, share_.data(), d_half_));
  a.diagonal().array() += y;
  if (!a.allFinite()) return false;  // a NaN must reach the eigensolver, and fail the run there
  const Eigen::LLT<Gram> llt(a);
  return llt.info() == Eigen::Success && (llt.matrixLLT().diagonal().array() > 0).all();
}

}  // namespace pdsfem::integrate

// Candidate search and momentum exchange. Validity of the candidate list: at a rebuild, take every
// node whose reference position lies within R + margin + max|u| of the sphere centre; a node outside
// that set is more than `margin` from the sphere, and it cannot close that gap in the next k steps
// while (max|v| + |V|) k dt < margin; half the margin is kept for velocities that grow. So the list holds every node
// that can touch the sphere.
#include "physics/sphere_contact.h"

#include <algorithm>
#include <cmath>

#include "physics/momentum_exchange.h"

namespace pdsfem::physics {

SphereContact::SphereContact(const model::Model& m, ContactModel kind, double restitution, double friction,
                             PenaltyLaw penalty)
    : m_(m), kind_(kind), restitution_(restitution), friction_(friction), penalty_(penalty) {
  const double volume = m.box[0] * m.box[1] * m.box[2];
  // About 8 nodes per cell on average.
  cell_size_ = std::cbrt(8.0 * volume / std::max<std::int64_t>(1, m.nodes));
  for (int i = 0; i < 3; ++i) cells_[i] = std::max(1, static_cast<int>(std::ceil(m.box[i] / cell_size_)));
  const std::int64_t cell_count = static_cast<std::int64_t>(cells_[0]) * cells_[1] * cells_[2];
  std::vector<std::int64_t> cell_of(m.nodes);
  cell_begin_.assign(cell_count + 1, 0);
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    int c[3];
    for (int i = 0; i < 3; ++i)
      c[i] = std::clamp(static_cast<int>(m.position[3 * n + i] / cell_size_), 0, cells_[i] - 1);
    cell_of[n] = (static_cast<std::int64_t>(c[2]) * cells_[1] + c[1]) * cells_[0] + c[0];
    ++cell_begin_[cell_of[n] + 1];
  }
  for (std::int64_t c = 0; c < cell_count; ++c) cell_begin_[c + 1] += cell_begin_[c];
  cell_nodes_.resize(m.nodes);
  std::vector<std::int64_t> fill(cell_begin_.begin(), cell_begin_.end() - 1);
  for (std::int64_t n = 0; n < m.nodes; ++n) cell_nodes_[fill[cell_of[n]]++] = static_cast<std::int32_t>(n);
}

void SphereContact::rebuild(const double* u, const double* v, const Sphere& s, double dt) {
  double max_u = 0, max_v = 0;
  const std::int64_t first = 3 * own_begin_, end = own_end_ < 0 ? 3 * m_.nodes : 3 * own_end_;
  for (std::int64_t i = first; i < end; ++i) max_u = std::max(max_u, std::abs(u[i]));
  for (std::int64_t i = first; i < end; ++i) max_v = std::max(max_v, std::abs(v[i]));
  if (max_over_ranks_) max_u = max_over_ranks_(max_u), max_v = max_over_ranks_(max_v);
  max_u *= std::sqrt(3.0), max_v *= std::sqrt(3.0);
  const double speed =
      max_v + std::sqrt(s.velocity[0] * s.velocity[0] + s.velocity[1] * s.velocity[1] + s.velocity[2] * s.velocity[2]);
  const double margin = std::max(0.05 * s.radius, 0.5 * cell_size_);
  const double reach = s.radius + margin + max_u;
  int lo[3], hi[3];
  for (int i = 0; i < 3; ++i) {
    lo[i] = std::clamp(static_cast<int>(std::floor((s.position[i] - reach) / cell_size_)), 0, cells_[i] - 1);
    hi[i] = std::clamp(static_cast<int>(std::floor((s.position[i] + reach) / cell_size_)), 0, cells_[i] - 1);
  }
  candidates_.clear();
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) {
        std::int64_t c = (static_cast<std::int64_t>(k) * cells_[1] + j) * cells_[0] + i;
        for (std::int64_t q = cell_begin_[c]; q < cell_begin_[c + 1]; ++q) {
          std::int32_t n = cell_nodes_[q];
          double d2 = 0;
          for (int a = 0; a < 3; ++a) d2 += std::pow(m_.position[3 * n + a] - s.position[a], 2);
          if (d2 <= reach * reach) candidates_.push_back(n);
        }
      }
  std::sort(candidates_.begin(), candidates_.end());
  steps_left_ = speed > 0 ? std::max<std::int64_t>(1, static_cast<std::int64_t>(0.5 * margin / (speed * dt))) : 1000000;
}

void SphereContact::exchange(std::int64_t n, const double normal[3], double* v, Sphere& s, ContactOutcome& out) const {
  const double m = m_.mass[n], big_m = s.mass, e = restitution_;
  double* vn = v + 3 * n;
  double before =
      0.5 * m * (vn[0] * vn[0] + vn[1] * vn[1] + vn[2] * vn[2]) +
      0.5 * big_m * (s.velocity[0] * s.velocity[0] + s.velocity[1] * s.velocity[1] + s.velocity[2] * s.velocity[2]);
  // v' = [v (m - e M) + V M (1 + e)] / (m + M) and V' = [V (M - e m) + v m (1 + e)] / (m + M) for
  // the components the model exchanges (momentum_exchange.h); a fixed component takes no part.
  double rel[3], w[3], J[3];
  for (int i = 0; i < 3; ++i) {
    rel[i] = vn[i] - s.velocity[i];
    w[i] = m_.inverse_mass_dof[3 * n + i] == 0 ? 0.0 : 1.0 / m + 1.0 / big_m;
  }
  contact_impulse(kind_, e, friction_, rel, normal, w, J);
  for (int i = 0; i < 3; ++i) {
    if (w[i] == 0) continue;
    vn[i] += J[i] / m;
    s.velocity[i] -= J[i] / big_m;
  }
  double after =
      0.5 * m * (vn[0] * vn[0] + vn[1] * vn[1] + vn[2] * vn[2]) +
      0.5 * big_m * (s.velocity[0] * s.velocity[0] + s.velocity[1] * s.velocity[1] + s.velocity[2] * s.velocity[2]);
  out.energy_loss += before - after;
  ++out.contacts;
}

void SphereContact::push(std::int64_t n, const double normal[3], double depth, double* v, Sphere& s,
                         ContactOutcome& out) const {
  const double m = m_.mass[n], dv = penalty_.dt * penalty_.rate * depth;  // the push per unit mass
  for (int i = 0; i < 3; ++i) {
    // A fixed component does not move (its support takes the push), but the sphere feels the
    // whole reaction: -dU/dc of the potential it is booked with.
    if (m_.inverse_mass_dof[3 * n + i] != 0) v[3 * n + i] += dv * normal[i];
    s.velocity[i] -= m * dv * normal[i] / s.mass;
  }
  out.stored_energy += 0.5 * m * penalty_.rate * depth * depth;
  out.inside_mass += m;
  ++out.contacts;
}

void SphereContact::own_nodes(std::int64_t begin, std::int64_t end, std::function<double(double)> max_over_ranks) {
  own_begin_ = begin, own_end_ = end;
  max_over_ranks_ = std::move(max_over_ranks);
}

const std::vector<std::int32_t>& SphereContact::prepare(const double* u, const double* v, const Sphere& s, double dt) {
  if (steps_left_-- <= 0) rebuild(u, v, s, dt);
  prepared_ = true;
  return candidates_;
}

namespace {

// The node's offset from the sphere's centre, d = x + u - c, and |d|^2.
double offset(const model::Model& m, const double* u, const Sphere& s, std::int32_t n, double d[3]) {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) d[i] = m.position[3 * n + i] + u[3 * n + i] - s.position[i], d2 += d[i] * d[i];
  return d2;
}

}  // namespace

void SphereContact::inside(const double* u, const Sphere& s, std::int64_t begin, std::int64_t end,
                           std::vector<std::int32_t>& nodes) const {
  nodes.clear();
  double d[3];
  for (std::int32_t n : candidates_)
    if (n >= begin && n < end && offset(m_, u, s, n, d) < s.radius * s.radius) nodes.push_back(n);
}

double SphereContact::potential(const double* u, const Sphere& s) const {
  if (penalty_.rate == 0) return 0;
  double sum = 0, d[3];
  for (std::int64_t n = 0; n < m_.nodes; ++n) {
    const double d2 = offset(m_, u, s, static_cast<std::int32_t>(n), d);
    if (d2 >= s.radius * s.radius) continue;
    const double depth = s.radius - std::sqrt(d2);
    sum += 0.5 * m_.mass[n] * penalty_.rate * depth * depth;
  }
  return sum;
}

ContactOutcome SphereContact::apply(const double* u, double* v, Sphere& s, double dt) {
  if (!prepared_) prepare(u, v, s, dt);
  return apply_to(candidates_, u, v, s);
}

ContactOutcome SphereContact::apply_to(const std::vector<std::int32_t>& nodes, const double* u, double* v, Sphere& s) {
  prepared_ = false;
  ContactOutcome out;
  const double r2 = s.radius * s.radius;
  for (std::int32_t n : nodes) {
    double d[3];
    const double d2 = offset(m_, u, s, n, d);
    if (d2 >= r2) continue;
    double len = std::sqrt(d2);
    double normal[3] = {d[0] / len, d[1] / len, d[2] / len};
    if (penalty_.rate > 0) {
      push(n, normal, s.radius - len, v, s, out);
      continue;
    }
    const double* vn = v + 3 * n;
    double approach =
        (vn[0] - s.velocity[0]) * normal[0] + (vn[1] - s.velocity[1]) * normal[1] + (vn[2] - s.velocity[2]) * normal[2];
    if (approach < 0) exchange(n, normal, v, s, out);
  }
  return out;
}

}  // namespace pdsfem::physics

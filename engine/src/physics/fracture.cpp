// Candidate selection, ordered breaking and crack-face collisions; the contract is in fracture.h.
#include "physics/fracture.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "physics/griffith.h"

namespace pdsfem::physics {

struct Fracture::Pending {
  double ratio;  // dW / (G_c A)
  std::int32_t edge;
};

namespace {

// Below this many candidates a parallel loop costs more than it saves.
constexpr std::int64_t kParallelCandidates = 2048;

// Break order: largest ratio first, ties by smaller edge id.
struct BreaksFirst {
  bool operator()(const std::pair<double, std::int32_t>& x, const std::pair<double, std::int32_t>& y) const {
    return x.first != y.first ? x.first > y.first : x.second < y.second;
  }
};

}  // namespace

Fracture::Fracture(model::Model& m, const FractureSettings& settings) : m_(m), settings_(settings) {
  in_front_.assign(m.edges.size(), 0);
}

double Fracture::ratio(const BoundaryRelease& release, std::int32_t edge) const {
  if (release.opening <= 0) return -1;
  if (settings_.compression_test == CompressionTest::kNormalStress && release.tension <= 0) return -1;
  return release.released / (settings_.fracture_energy * m_.edge_area[edge]);
}

void Fracture::restore(const std::vector<std::uint8_t>& broken) {
  apply_broken_set(m_, broken);
  front_.clear();
  faces_.clear();
  std::fill(in_front_.begin(), in_front_.end(), 0);
  const std::int32_t edges = static_cast<std::int32_t>(m_.edges.size());
  for (std::int32_t e = 0; e < edges; ++e)
    if (broken[e]) {
      faces_.push_back({e, boundary_normal(m_, e)});
      add_neighbours_to_front(e, broken);
    }
}

void Fracture::add_neighbours_to_front(std::int32_t edge, const std::vector<std::uint8_t>& broken) {
  for (std::int64_t k = m_.edge_facet_begin[edge]; k < m_.edge_facet_begin[edge + 1]; ++k) {
    const std::int64_t t = m_.edge_facets[k] / 6;
    for (int e = 0; e < 6; ++e) {
      const std::int32_t id = m_.tet_edge[6 * t + e];
      if (broken[id] || in_front_[id]) continue;
      in_front_[id] = 1;
      front_.push_back(id);
    }
  }
}

void Fracture::apply_break(std::int32_t edge, std::vector<std::uint8_t>& broken) {
  broken[edge] = 1;
  for (std::int64_t k = m_.edge_facet_begin[edge]; k < m_.edge_facet_begin[edge + 1]; ++k)
    set_broken_tet_gradient(m_, broken, m_.edge_facets[k] / 6);
  faces_.push_back({edge, boundary_normal(m_, edge)});
  add_neighbours_to_front(edge, broken);
}

void Fracture::collect_front_candidates(const double* u, const std::vector<std::uint8_t>& broken,
                                        std::vector<Pending>& out) {
  // Drop boundaries that broke since the last call; the front's order does not matter (the
  // passing ones are sorted below).
  std::size_t kept = 0;
  for (std::int32_t id : front_) {
    if (broken[id]) {
      in_front_[id] = 0;
    } else {
      front_[kept++] = id;
    }
  }
  front_.resize(kept);
  const std::int64_t n = static_cast<std::int64_t>(front_.size());
  std::vector<double> r(n);
  // A gather costs one tet stress per tet around each candidate (about 5), a sweep one per tet:
  // past a fifth of the tets' worth of candidates the sweep is cheaper. Same bits either way.
  if (5 * n > static_cast<std::int64_t>(m_.tets.size())) {
    all_boundary_releases(m_, u, scan_);
    for (std::int64_t i = 0; i < n; ++i) r[i] = ratio(scan_[front_[i]], front_[i]);
  } else {
#pragma omp parallel for schedule(dynamic, 256) if (n > kParallelCandidates)
    for (std::int64_t i = 0; i < n; ++i) {
      r[i] = ratio(boundary_release(m_, u, front_[i]), front_[i]);
    }
  }
  for (std::int64_t i = 0; i < n; ++i)
    if (r[i] >= 1) out.push_back({r[i], front_[i]});
}

bool Fracture::may_nucleate(std::int32_t edge) const {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double mid = 0.5 * (m_.position[3 * m_.edges[edge][0] + i] + m_.position[3 * m_.edges[edge][1] + i]);
    d2 += (mid - settings_.impact_point[i]) * (mid - settings_.impact_point[i]);
  }
  return d2 <= settings_.nucleation_radius * settings_.nucleation_radius;
}

void Fracture::collect_full_scan(const double* u, const std::vector<std::uint8_t>& broken, std::vector<Pending>& out) {
  all_boundary_releases(m_, u, scan_);
  const std::int32_t edges = static_cast<std::int32_t>(m_.edges.size());
  for (std::int32_t e = 0; e < edges; ++e) {
    if (broken[e]) continue;
    if (!in_front_[e] && !may_nucleate(e)) continue;
    const double r = ratio(scan_[e], e);
    if (r >= 1) out.push_back({r, e});
  }
}

BreakOutcome Fracture::break_boundaries(const double* u, std::vector<std::uint8_t>& broken, std::int64_t step,
                                        std::vector<std::int32_t>& order) {
  BreakOutcome out;
  std::vector<Pending> passing;
  out.full_scan = settings_.full_scan_interval > 0 && step % settings_.full_scan_interval == 0;
  if (out.full_scan) {
    collect_full_scan(u, broken, passing);
    out.evaluated = static_cast<std::int64_t>(m_.edges.size());
  } else {
    collect_front_candidates(u, broken, passing);
    out.evaluated = static_cast<std::int64_t>(front_.size());
  }
  if (passing.empty()) return out;

  // The passing set, in break order, and each member's current ratio.
  std::set<std::pair<double, std::int32_t>, BreaksFirst> queue;
  std::map<std::int32_t, double> current;
  for (const Pending& p : passing) {
    queue.insert({p.ratio, p.edge});
    current[p.edge] = p.ratio;
  }
  std::vector<std::int32_t> neighbours;
  const std::size_t faces_before = faces_.size();
  while (!queue.empty()) {
    const auto [r, edge] = *queue.begin();
    queue.erase(queue.begin());
    current.erase(edge);
    const double area = m_.edge_area[edge];
    apply_break(edge, broken);
    order.push_back(edge);
    out.breaks += 1;
    out.area += area;
    out.surface_energy += settings_.fracture_energy * area;
    out.break_loss += (r - 1) * settings_.fracture_energy * area;
    // Re-evaluate the still-pending boundaries that share a tet with this one.
    neighbours.clear();
    for (std::int64_t k = m_.edge_facet_begin[edge]; k < m_.edge_facet_begin[edge + 1]; ++k) {
      const std::int64_t t = m_.edge_facets[k] / 6;
      for (int e = 0; e < 6; ++e) neighbours.push_back(m_.tet_edge[6 * t + e]);
    }
    std::sort(neighbours.begin(), neighbours.end());
    neighbours.erase(std::unique(neighbours.begin(), neighbours.end()), neighbours.end());
    for (std::int32_t id : neighbours) {
      auto it = current.find(id);
      if (it == current.end()) continue;
      queue.erase({it->second, id});
      out.evaluated += 1;
      const double again = ratio(boundary_release(m_, u, id), id);
      if (again >= 1) {
        it->second = again;
        queue.insert({again, id});
      } else {
        current.erase(it);
      }
    }
  }
  // Keep the collision list sorted by edge id.
  std::sort(faces_.begin() + static_cast<std::ptrdiff_t>(faces_before), faces_.end(),
            [](const BrokenFace& x, const BrokenFace& y) { return x.edge < y.edge; });
  std::inplace_merge(faces_.begin(), faces_.begin() + static_cast<std::ptrdiff_t>(faces_before), faces_.end(),
                     [](const BrokenFace& x, const BrokenFace& y) { return x.edge < y.edge; });
  return out;
}

CollisionOutcome Fracture::collide(const double* u, double* v) const {
  CollisionOutcome out;
  const double e = settings_.restitution;
  const double* w = m_.inverse_mass_dof.data();
  for (const BrokenFace& face : faces_) {
    const std::int64_t a = m_.edges[face.edge][0], b = m_.edges[face.edge][1];
    const auto& n = face.normal;
    double gap = 0, approach = 0;
    for (int i = 0; i < 3; ++i) {
      gap += (u[3 * b + i] - u[3 * a + i]) * n[i];
      approach += (v[3 * b + i] - v[3 * a + i]) * n[i];
    }
    if (gap > 0 || approach >= 0) continue;
    double* va = v + 3 * a;
    double* vb = v + 3 * b;
    const double ma = m_.mass[a], mb = m_.mass[b];
    const double before = 0.5 * ma * (va[0] * va[0] + va[1] * va[1] + va[2] * va[2]) +
                          0.5 * mb * (vb[0] * vb[0] + vb[1] * vb[1] + vb[2] * vb[2]);
    double rel[3];
    for (int i = 0; i < 3; ++i) rel[i] = vb[i] - va[i];
    if (settings_.collision_model == ContactModel::kFrictionless)
      for (int i = 0; i < 3; ++i) rel[i] = approach * n[i];
    // Per component, an impulse that turns the relative velocity into -e times itself; a fixed
    // component (inverse mass 0) acts as a wall. With both free this is the study's exchange
    // v_b' = [v_b (m_b - e m_a) + v_a m_a (1 + e)] / (m_a + m_b) and its mirror for a.
    for (int i = 0; i < 3; ++i) {
      const double wa = w[3 * a + i], wb = w[3 * b + i];
      if (wa + wb == 0) continue;
      const double impulse = -(1 + e) * rel[i] / (wa + wb);
      vb[i] += wb * impulse;
      va[i] -= wa * impulse;
    }
    const double after = 0.5 * ma * (va[0] * va[0] + va[1] * va[1] + va[2] * va[2]) +
                         0.5 * mb * (vb[0] * vb[0] + vb[1] * vb[1] + vb[2] * vb[2]);
    out.energy_loss += before - after;
    out.collisions += 1;
  }
  return out;
}

CrackFront crack_front(const model::Model& m, const std::vector<std::int64_t>& break_step,
                       const std::vector<std::int32_t>& break_edge, double dt, const std::array<double, 3>& origin,
                       double sample_interval, double window) {
  CrackFront front;
  front.window = window;
  if (break_edge.empty()) return front;
  const double end = static_cast<double>(break_step.back()) * dt;
  double reach = 0;
  std::size_t next = 0;
  for (double t = 0; t <= end + sample_interval; t += sample_interval) {
    while (next < break_edge.size() && static_cast<double>(break_step[next]) * dt <= t) {
      const auto& ab = m.edges[break_edge[next]];
      double d2 = 0;
      for (int i = 0; i < 3; ++i) {
        const double mid = 0.5 * (m.position[3 * ab[0] + i] + m.position[3 * ab[1] + i]);
        d2 += (mid - origin[i]) * (mid - origin[i]);
      }
      reach = std::max(reach, std::sqrt(d2));
      ++next;
    }
    front.time.push_back(t);
    front.distance.push_back(reach);
  }
  const std::size_t lag = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(window / sample_interval)));
  for (std::size_t i = 0; i + lag < front.distance.size(); ++i)
    front.max_speed = std::max(front.max_speed,
                               (front.distance[i + lag] - front.distance[i]) / (front.time[i + lag] - front.time[i]));
  return front;
}

}  // namespace pdsfem::physics

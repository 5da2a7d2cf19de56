// Mesh quality: dihedral angles, radius ratio, volumes, edges and the time-step cost of bad tets.
//
// Why the frequency factor: the explicit step is limited by the largest element frequency. For a
// linear tet with lumped mass, omega^2 ~ lambda_max(K) / m with K ~ E V sum_i grad(N_i)^2,
// |grad N_i| = A_i / (3V) and m = rho V / 4, so omega ~ c sqrt(sum_i A_i^2) / V. A regular tet of edge L
// has sqrt(sum A_i^2) / V = 3 sqrt(6) / L. The frequency factor of a tet is its value over that of
// the regular tet with the same mean edge: the factor by which that tet alone cuts the stable step
// compared with a well-shaped tet of its size. 1 for the regular tet; a sliver (four nearly coplanar
// nodes, normal edges, no volume) drives it to infinity. build_mesh refuses meshes whose worst factor
// exceeds kMaxFrequencyFactor (pdsfem/mesh.h).
#include "mesh/quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pdsfem::mesh_detail {
namespace {

using Vec = std::array<double, 3>;

Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Vec& a) { return std::sqrt(dot(a, a)); }
Vec scaled(const Vec& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }

Vec node(const Mesh& mesh, std::int32_t i) { return {mesh.x[i], mesh.y[i], mesh.z[i]}; }

// sqrt(sum A_i^2) / V of the regular tet of edge L, times L.
const double kRegularFrequencyTimesEdge = 3.0 * std::sqrt(6.0);
constexpr int kEdgeNodes[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

void measure_edges(const std::array<Vec, 4>& p, TetShape& s) {
  s.min_edge = std::numeric_limits<double>::infinity();
  double sum = 0;
  for (const auto& e : kEdgeNodes) {
    double l = norm(sub(p[e[1]], p[e[0]]));
    s.min_edge = std::min(s.min_edge, l);
    s.max_edge = std::max(s.max_edge, l);
    sum += l;
  }
  s.mean_edge = sum / 6;
}

// Dihedral angle along edge (i, j) is the angle between the faces opposite the other two nodes k, l;
// with g the barycentric gradients (inward normals over altitudes), cos = -g_k.g_l / |g_k||g_l|.
void measure_angles(const std::array<Vec, 4>& g, TetShape& s) {
  s.min_dihedral = M_PI;
  s.max_dihedral = 0;
  for (const auto& e : kEdgeNodes) {
    int k = 0, l = 0;
    for (int m = 0, found = 0; m < 4; ++m) {
      if (m == e[0] || m == e[1]) continue;
      (found++ ? l : k) = m;
    }
    double c = -dot(g[k], g[l]) / (norm(g[k]) * norm(g[l]));
    double a = std::acos(std::clamp(c, -1.0, 1.0));
    s.min_dihedral = std::min(s.min_dihedral, a);
    s.max_dihedral = std::max(s.max_dihedral, a);
  }
}

}  // namespace

TetShape tet_shape(const Mesh& mesh, const std::array<std::int32_t, 4>& tet) {
  return tet_shape({node(mesh, tet[0]), node(mesh, tet[1]), node(mesh, tet[2]), node(mesh, tet[3])});
}

double signed_volume6(const std::vector<double>& xyz, const std::array<std::int32_t, 4>& tet) {
  std::array<Vec, 4> p;
  for (int a = 0; a < 4; ++a) p[a] = {xyz[3 * tet[a]], xyz[3 * tet[a] + 1], xyz[3 * tet[a] + 2]};
  return dot(sub(p[1], p[0]), cross(sub(p[2], p[0]), sub(p[3], p[0])));
}

// The repair tests every tet, so this is tet_shape's frequency factor without the angles and radii.
double frequency_factor(const std::vector<double>& xyz, const std::array<std::int32_t, 4>& tet) {
  std::array<Vec, 4> p;
  for (int a = 0; a < 4; ++a) p[a] = {xyz[3 * tet[a]], xyz[3 * tet[a] + 1], xyz[3 * tet[a] + 2]};
  Vec v1 = sub(p[1], p[0]), v2 = sub(p[2], p[0]), v3 = sub(p[3], p[0]);
  Vec c23 = cross(v2, v3), c31 = cross(v3, v1), c12 = cross(v1, v2);
  double det = dot(v1, c23);
  if (!(det > 0)) return std::numeric_limits<double>::infinity();
  Vec c0 = {c23[0] + c31[0] + c12[0], c23[1] + c31[1] + c12[1], c23[2] + c31[2] + c12[2]};
  // |c_k| = 2 A_k, so sqrt(sum A^2) / V = 3 sqrt(sum |c_k|^2) / det.
  double area_term = 3 * std::sqrt(dot(c23, c23) + dot(c31, c31) + dot(c12, c12) + dot(c0, c0)) / det;
  double edges = 0;
  for (const auto& e : kEdgeNodes) edges += norm(sub(p[e[1]], p[e[0]]));
  return area_term * (edges / 6) / kRegularFrequencyTimesEdge;
}

TetShape tet_shape(const std::array<std::array<double, 3>, 4>& p) {
  TetShape s;
  measure_edges(p, s);
  Vec v1 = sub(p[1], p[0]), v2 = sub(p[2], p[0]), v3 = sub(p[3], p[0]);
  Vec c23 = cross(v2, v3), c31 = cross(v3, v1), c12 = cross(v1, v2);
  double det = dot(v1, c23);
  s.volume = det / 6;
  if (!(det > 0)) {
    s.frequency = s.frequency_factor = std::numeric_limits<double>::infinity();
    return s;
  }
  std::array<Vec, 4> g = {Vec{}, scaled(c23, 1 / det), scaled(c31, 1 / det), scaled(c12, 1 / det)};
  g[0] = {-(g[1][0] + g[2][0] + g[3][0]), -(g[1][1] + g[2][1] + g[3][1]), -(g[1][2] + g[2][2] + g[3][2])};
  measure_angles(g, s);
  double area_sum = 0, area_sq = 0;
  for (const Vec& gk : g) {
    double a = norm(gk) * det / 2;  // |grad lambda_k| = A_k / (3V)
    area_sum += a;
    area_sq += a * a;
  }
  double r_in = 3 * s.volume / area_sum;
  Vec centre = scaled({dot(v1, v1) * c23[0] + dot(v2, v2) * c31[0] + dot(v3, v3) * c12[0],
                       dot(v1, v1) * c23[1] + dot(v2, v2) * c31[1] + dot(v3, v3) * c12[1],
                       dot(v1, v1) * c23[2] + dot(v2, v2) * c31[2] + dot(v3, v3) * c12[2]},
                      1 / (2 * det));
  s.radius_ratio = 3 * r_in / norm(centre);
  s.frequency = std::sqrt(area_sq) / s.volume;
  s.frequency_factor = s.frequency * s.mean_edge / kRegularFrequencyTimesEdge;
  return s;
}

namespace {

// True when three of the tet's nodes lie exactly on one face of the box.
bool has_face_on_box(const Mesh& mesh, const std::array<std::int32_t, 4>& t) {
  const std::vector<double>* c[3] = {&mesh.x, &mesh.y, &mesh.z};
  for (int d = 0; d < 3; ++d) {
    for (double side : {0.0, mesh.box[d]}) {
      int on = 0;
      for (std::int32_t i : t) on += (*c[d])[i] == side;
      if (on >= 3) return true;
    }
  }
  return false;
}

}  // namespace

std::int64_t remove_flat_hull_tets(Mesh& mesh) {
  const double regular_volume_per_edge3 = 1 / (6 * std::sqrt(2.0));
  // The cheap face test first: it rules out all but the hull tets.
  auto flat_on_hull = [&](const std::array<std::int32_t, 4>& t) {
    if (!has_face_on_box(mesh, t)) return false;
    TetShape s = tet_shape(mesh, t);
    double l = s.mean_edge;
    return s.volume < kFlatVolumeFraction * regular_volume_per_edge3 * l * l * l;
  };
  auto kept = std::remove_if(mesh.tets.begin(), mesh.tets.end(), flat_on_hull);
  std::int64_t removed = mesh.tets.end() - kept;
  mesh.tets.erase(kept, mesh.tets.end());
  return removed;
}

}  // namespace pdsfem::mesh_detail

namespace pdsfem {

MeshQuality measure_quality(const Mesh& mesh) {
  MeshQuality q;
  if (mesh.tets.empty()) return q;
  const double inf = std::numeric_limits<double>::infinity();
  q.min_dihedral_deg = q.min_radius_ratio = q.min_volume = q.min_edge = inf;
  double ratio_sum = 0, max_frequency = 0, max_regular_frequency = 0;
  for (const auto& t : mesh.tets) {
    mesh_detail::TetShape s = mesh_detail::tet_shape(mesh, t);
    q.min_dihedral_deg = std::min(q.min_dihedral_deg, s.min_dihedral * 180 / M_PI);
    q.max_dihedral_deg = std::max(q.max_dihedral_deg, s.max_dihedral * 180 / M_PI);
    q.min_radius_ratio = std::min(q.min_radius_ratio, s.radius_ratio);
    ratio_sum += s.radius_ratio;
    q.min_volume = std::min(q.min_volume, s.volume);
    q.slivers += s.radius_ratio < kSliverRadiusRatio;
    q.min_edge = std::min(q.min_edge, s.min_edge);
    q.max_edge = std::max(q.max_edge, s.max_edge);
    q.max_frequency_factor = std::max(q.max_frequency_factor, s.frequency_factor);
    max_frequency = std::max(max_frequency, s.frequency);
    max_regular_frequency = std::max(max_regular_frequency, mesh_detail::kRegularFrequencyTimesEdge / s.mean_edge);
  }
  q.mean_radius_ratio = ratio_sum / static_cast<double>(mesh.tets.size());
  q.dt_ratio = max_frequency / max_regular_frequency;
  return q;
}

}  // namespace pdsfem

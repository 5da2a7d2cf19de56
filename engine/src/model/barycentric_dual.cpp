// The barycentric (median) dual of the tet mesh. Inside a tet, the boundary between the cells of
// nodes a and b is the two triangles (m_ab, g_abc, g_T) and (m_ab, g_abd, g_T); all four points have
// equal barycentric weights of a and b, so the facet is planar with normal along grad(N_b - N_a).
// Identity used by the tests: grad N_a = -(1/V) * sum over b != a of s_ab.
#include "model/barycentric_dual.h"

#include <algorithm>
#include <cmath>

namespace pdsfem::model {
namespace {

using Vec3 = std::array<double, 3>;

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

Vec3 mean(std::initializer_list<Vec3> points) {
  Vec3 m = {0, 0, 0};
  for (const Vec3& p : points)
    for (int i = 0; i < 3; ++i) m[i] += p[i];
  for (int i = 0; i < 3; ++i) m[i] /= static_cast<double>(points.size());
  return m;
}

}  // namespace

void tet_facets(const std::array<std::array<double, 3>, 4>& p, const TetGradient& grad,
                std::array<std::array<double, 3>, 6>& vectors, std::array<double, 6>& areas) {
  Vec3 g[4];
  for (int a = 1; a < 4; ++a) g[a] = {grad.g[3 * (a - 1)], grad.g[3 * (a - 1) + 1], grad.g[3 * (a - 1) + 2]};
  g[0] = {-(g[1][0] + g[2][0] + g[3][0]), -(g[1][1] + g[2][1] + g[3][1]), -(g[1][2] + g[2][2] + g[3][2])};
  const Vec3 centroid = mean({p[0], p[1], p[2], p[3]});
  for (int e = 0; e < 6; ++e) {
    int a = kTetEdges[e][0], b = kTetEdges[e][1];
    int c = -1, d = -1;
    for (int k = 0; k < 4; ++k)
      if (k != a && k != b) (c < 0 ? c : d) = k;
    const Vec3 m = mean({p[a], p[b]});
    const Vec3 gc = mean({p[a], p[b], p[c]});
    const Vec3 gd = mean({p[a], p[b], p[d]});
    double area = 0.5 * norm(cross(sub(gc, m), sub(centroid, m))) + 0.5 * norm(cross(sub(gd, m), sub(centroid, m)));
    Vec3 dir = sub(g[b], g[a]);  // outward of a's cell
    double len = norm(dir);
    for (int i = 0; i < 3; ++i) vectors[e][i] = area * dir[i] / len;
    areas[e] = area;
  }
}

void build_dual(Model& model) {
  const std::int64_t tet_count = static_cast<std::int64_t>(model.tets.size());
  model.facet_vector.resize(6 * tet_count);
  model.facet_area.resize(6 * tet_count);
  // Edge keys (a < b, tet-local edge slot), sorted: equal keys are the tets around one boundary.
  std::vector<std::pair<std::uint64_t, std::int64_t>> keys(6 * tet_count);
  for (std::int64_t t = 0; t < tet_count; ++t) {
    std::array<std::array<double, 3>, 4> p;
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < 3; ++i) p[k][i] = model.position[3 * model.tets[t][k] + i];
    std::array<std::array<double, 3>, 6> vectors;
    std::array<double, 6> areas;
    tet_facets(p, model.grad[t], vectors, areas);
    for (int e = 0; e < 6; ++e) {
      model.facet_vector[6 * t + e] = vectors[e];
      model.facet_area[6 * t + e] = areas[e];
      std::uint64_t a = static_cast<std::uint32_t>(model.tets[t][kTetEdges[e][0]]);
      std::uint64_t b = static_cast<std::uint32_t>(model.tets[t][kTetEdges[e][1]]);
      keys[6 * t + e] = {std::min(a, b) << 32 | std::max(a, b), 6 * t + e};
    }
  }
  std::sort(keys.begin(), keys.end());
  // Sized to the boundary count before they are filled: grown by doubling, the three per-boundary
  // lists kept up to twice their size for the whole run (3% of the heap peak of a fracture-enabled
  // 175,574-node plate, heaptrack; docs/parallel.md).
  std::size_t boundaries = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) boundaries += i == 0 || keys[i].first != keys[i - 1].first;
  model.tet_edge.resize(6 * tet_count);
  model.edges.clear();
  model.edges.reserve(boundaries);
  model.edge_facet_begin.clear();
  model.edge_facet_begin.reserve(boundaries + 1);
  model.edge_facet_begin.push_back(0);
  model.edge_facets.resize(keys.size());
  model.edge_area.clear();
  model.edge_area.reserve(boundaries);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (i == 0 || keys[i].first != keys[i - 1].first) {
      if (i > 0) model.edge_facet_begin.push_back(static_cast<std::int64_t>(i));
      model.edges.push_back(
          {static_cast<std::int32_t>(keys[i].first >> 32), static_cast<std::int32_t>(keys[i].first & 0xffffffffu)});
      model.edge_area.push_back(0);
    }
    model.edge_facets[i] = keys[i].second;
    model.tet_edge[keys[i].second] = static_cast<std::int32_t>(model.edges.size() - 1);
    model.edge_area.back() += model.facet_area[keys[i].second];
  }
  model.edge_facet_begin.push_back(static_cast<std::int64_t>(keys.size()));
}

}  // namespace pdsfem::model

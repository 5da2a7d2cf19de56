// Crack facets and the crack triangle surface from the model's tets and the broken set.
#include "analysis/crack_facets.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "analysis/hertz.h"

namespace pdsfem::analysis {
namespace {

using Vec3 = std::array<double, 3>;

Vec3 node(const model::Model& m, std::int32_t n) {
  return {m.position[3 * n], m.position[3 * n + 1], m.position[3 * n + 2]};
}

Vec3 mean(std::initializer_list<Vec3> points) {
  Vec3 r = {0, 0, 0};
  for (const Vec3& p : points)
    for (int i = 0; i < 3; ++i) r[i] += p[i] / static_cast<double>(points.size());
  return r;
}

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const Vec3 w = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  return 0.5 * std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
}

// The two triangles of the facet in tet slot 6t+e, as node-id tuples of what each corner averages:
// {a,b} (edge midpoint), {a,b,c} (face centroid), {all four} (tet centroid).
struct SlotCorners {
  std::int32_t a, b, c, d;  // a, b: the edge; c, d: the other two corners
  std::int64_t tet;
};

SlotCorners slot_corners(const model::Model& m, std::int64_t slot) {
  const std::int64_t t = slot / 6;
  const int e = static_cast<int>(slot % 6);
  const auto& tet = m.tets[t];
  const int la = model::kTetEdges[e][0], lb = model::kTetEdges[e][1];
  int lc = -1, ld = -1;
  for (int k = 0; k < 4; ++k)
    if (k != la && k != lb) (lc < 0 ? lc : ld) = k;
  return {tet[la], tet[lb], tet[lc], tet[ld], t};
}

}  // namespace

ImpactFrame impact_frame(const Scene& scene) {
  const ImpactGeometry g = impact_geometry(scene);
  ImpactFrame f;
  f.point = g.impact_point;
  f.edge_distance = scene.impactor.edge_distance;
  f.sphere_radius = g.radius;
  f.contact_radius = hertz_impact(scene).contact_radius;
  return f;
}

std::vector<CrackFacet> crack_facets(const model::Model& m, const std::vector<std::uint8_t>& broken) {
  std::vector<CrackFacet> out;
  for (std::size_t e = 0; e < m.edges.size(); ++e) {
    if (!broken[e]) continue;
    CrackFacet f;
    f.edge = static_cast<std::int32_t>(e);
    Vec3 weighted = {0, 0, 0}, vector = {0, 0, 0};
    for (std::int64_t s = m.edge_facet_begin[e]; s < m.edge_facet_begin[e + 1]; ++s) {
      const std::int64_t slot = m.edge_facets[s];
      const SlotCorners k = slot_corners(m, slot);
      const Vec3 mid = mean({node(m, k.a), node(m, k.b)});
      const Vec3 tc = mean({node(m, k.a), node(m, k.b), node(m, k.c), node(m, k.d)});
      for (std::int32_t other : {k.c, k.d}) {
        const Vec3 fc = mean({node(m, k.a), node(m, k.b), node(m, other)});
        const double area = triangle_area(mid, fc, tc);
        const Vec3 centre = mean({mid, fc, tc});
        for (int i = 0; i < 3; ++i) weighted[i] += area * centre[i];
        f.area += area;
      }
      // The slot's area vector points from its local first node to its second; flip it to a -> b.
      const double sign = k.a == m.edges[e][0] ? 1.0 : -1.0;
      for (int i = 0; i < 3; ++i) vector[i] += sign * m.facet_vector[slot][i];
    }
    const double len = std::sqrt(vector[0] * vector[0] + vector[1] * vector[1] + vector[2] * vector[2]);
    for (int i = 0; i < 3; ++i) {
      f.centroid[i] = f.area > 0 ? weighted[i] / f.area : 0;
      f.normal[i] = len > 0 ? vector[i] / len : 0;
    }
    out.push_back(f);
  }
  return out;
}

io::CrackSurface crack_surface(const model::Model& m, const std::vector<std::uint8_t>& broken,
                               const ImpactFrame& frame) {
  io::CrackSurface s;
  s.box = m.box;
  s.impact_point = frame.point;
  s.sphere_radius = frame.sphere_radius;
  s.edge_distance = frame.edge_distance;
  // Corner keys: edge midpoints by edge id, tet centroids by tet id, face centroids by sorted ids.
  std::unordered_map<std::int64_t, std::int64_t> mid_index, tet_index;
  std::map<std::array<std::int32_t, 3>, std::int64_t> face_index;
  auto add_point = [&](const Vec3& p) {
    s.points.insert(s.points.end(), p.begin(), p.end());
    return static_cast<std::int64_t>(s.points.size() / 3 - 1);
  };
  for (std::size_t e = 0; e < m.edges.size(); ++e) {
    if (!broken[e]) continue;
    s.broken_boundaries += 1;
    s.broken_area += m.edge_area[e];
    const std::int32_t a = m.edges[e][0], b = m.edges[e][1];
    auto [mid_it, mid_new] = mid_index.try_emplace(static_cast<std::int64_t>(e), 0);
    if (mid_new) mid_it->second = add_point(mean({node(m, a), node(m, b)}));
    for (std::int64_t i = m.edge_facet_begin[e]; i < m.edge_facet_begin[e + 1]; ++i) {
      const SlotCorners k = slot_corners(m, m.edge_facets[i]);
      auto [tet_it, tet_new] = tet_index.try_emplace(k.tet, 0);
      if (tet_new) tet_it->second = add_point(mean({node(m, k.a), node(m, k.b), node(m, k.c), node(m, k.d)}));
      for (std::int32_t other : {k.c, k.d}) {
        std::array<std::int32_t, 3> key = {a, b, other};
        std::sort(key.begin(), key.end());
        auto [face_it, face_new] = face_index.try_emplace(key, 0);
        if (face_new) face_it->second = add_point(mean({node(m, key[0]), node(m, key[1]), node(m, key[2])}));
        const std::array<std::int64_t, 3> tri = {mid_it->second, face_it->second, tet_it->second};
        double y = 0;
        for (std::int64_t p : tri) y += s.points[3 * p + 1] / 3;
        s.triangles.push_back(tri);
        s.depth.push_back(m.box[1] - y);
        s.edge.push_back(static_cast<std::int64_t>(e));
      }
    }
  }
  return s;
}

}  // namespace pdsfem::analysis

// Crack facets and the crack triangle surface from the model's tets and the broken set.
#include "analysis/crack_facets.h"

#include <algorithm>
#include <cmath>
#include <vector>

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

// The point index of each face centroid, keyed by the face's sorted node ids: open addressing
// with linear probing over a table at most half full (a std::map of them took 0.6 s of a
// 2.2 M-triangle surface). Lookups alone decide which slot a key takes, so the indices do not
// depend on the table.
class FaceIndex {
 public:
  explicit FaceIndex(std::size_t keys) {
    std::size_t capacity = 16;
    while (capacity < 2 * keys) capacity *= 2;
    slots_.assign(capacity, Slot{});
    mask_ = capacity - 1;
  }
  // The value stored for `key`, or `value` stored for it now (`inserted` says which).
  std::int64_t find_or_insert(const std::array<std::int32_t, 3>& key, std::int64_t value, bool& inserted) {
    std::uint64_t h = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(key[0])) * 0x9e3779b97f4a7c15ull) ^
                      (static_cast<std::uint64_t>(static_cast<std::uint32_t>(key[1])) * 0xc2b2ae3d27d4eb4full) ^
                      (static_cast<std::uint64_t>(static_cast<std::uint32_t>(key[2])) * 0x165667b19e3779f9ull);
    for (std::size_t i = (h ^ (h >> 29)) & mask_;; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (s.value < 0) {
        s.key = key, s.value = value, inserted = true;
        return value;
      }
      if (s.key == key) {
        inserted = false;
        return s.value;
      }
    }
  }

 private:
  struct Slot {
    std::array<std::int32_t, 3> key{};
    std::int64_t value = -1;
  };
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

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
  // Corners: each broken edge's midpoint once, tet centroids by tet id, face centroids by sorted ids,
  // each added to the points where first met.
  // An edge in k tets has k faces round it, k + 1 on the plate's surface: at most slots + edges.
  std::size_t faces = 0;
  for (std::size_t e = 0; e < m.edges.size(); ++e)
    if (broken[e]) faces += static_cast<std::size_t>(m.edge_facet_begin[e + 1] - m.edge_facet_begin[e]) + 1;
  std::vector<std::int64_t> tet_index(m.tets.size(), -1);
  FaceIndex face_index(faces);
  auto add_point = [&](const Vec3& p) {
    s.points.insert(s.points.end(), p.begin(), p.end());
    return static_cast<std::int64_t>(s.points.size() / 3 - 1);
  };
  for (std::size_t e = 0; e < m.edges.size(); ++e) {
    if (!broken[e]) continue;
    s.broken_boundaries += 1;
    s.broken_area += m.edge_area[e];
    const std::int32_t a = m.edges[e][0], b = m.edges[e][1];
    const std::int64_t mid = add_point(mean({node(m, a), node(m, b)}));
    for (std::int64_t i = m.edge_facet_begin[e]; i < m.edge_facet_begin[e + 1]; ++i) {
      const SlotCorners k = slot_corners(m, m.edge_facets[i]);
      std::int64_t& tet = tet_index[k.tet];
      if (tet < 0) tet = add_point(mean({node(m, k.a), node(m, k.b), node(m, k.c), node(m, k.d)}));
      for (std::int32_t other : {k.c, k.d}) {
        std::array<std::int32_t, 3> key = {a, b, other};
        std::sort(key.begin(), key.end());
        bool inserted = false;
        const std::int64_t next = static_cast<std::int64_t>(s.points.size() / 3);
        const std::int64_t face = face_index.find_or_insert(key, next, inserted);
        if (inserted) add_point(mean({node(m, key[0]), node(m, key[1]), node(m, key[2])}));
        const std::array<std::int64_t, 3> tri = {mid, face, tet};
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

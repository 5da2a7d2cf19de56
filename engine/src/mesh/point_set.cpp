// The graded BCC point set. A root grid of near-cubic cells covers the plate; a cell splits into
// eight while it is coarser than the BCC edge the sizing function asks for near it, then the octree
// is 2:1 balanced across faces, edges and corners so that neighbouring cells differ by at most one
// level. The points are the leaves' corners (deduplicated on the integer grid of the finest level)
// and centres: inside a uniform region that is the BCC lattice, whose Delaunay tetrahedra are all
// congruent and well shaped. Each point is then moved by a hash of its integer coordinate and the
// seed (no global RNG state, so the result does not depend on order or threads), in the directions
// that keep it on its box face or edge, so the convex hull stays exactly the box.
#include "mesh/point_set.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <unordered_set>

#include "pdsfem/mesh.h"

namespace pdsfem::mesh_detail {
namespace {

// A BCC lattice of edge a holds 2 points per a^3, so spacing h = (a^3 / 2)^(1/3) means a = 2^(1/3) h.
constexpr double kBccEdgePerSpacing = 1.2599210498948732;

// Integer coordinates on the grid one level finer than the finest cells (so cell centres are integer
// too), 21 bits an axis, packed in one 64-bit key.
constexpr int kBits = 21;
constexpr std::int64_t kAxisLimit = std::int64_t{1} << kBits;

using Key = std::uint64_t;
using Index3 = std::array<std::int64_t, 3>;

Key pack(const Index3& i) {
  return static_cast<Key>(i[0]) | (static_cast<Key>(i[1]) << kBits) | (static_cast<Key>(i[2]) << (2 * kBits));
}

Index3 unpack(Key key) {
  const Key mask = static_cast<Key>(kAxisLimit - 1);
  return {static_cast<std::int64_t>(key & mask), static_cast<std::int64_t>((key >> kBits) & mask),
          static_cast<std::int64_t>((key >> (2 * kBits)) & mask)};
}

Key parent_key(Key key) {
  Index3 i = unpack(key);
  return pack({i[0] >> 1, i[1] >> 1, i[2] >> 1});
}

// The octree: the root grid and, per level, the set of cells that are split. A cell of level l
// exists when it is a root (l = 0) or a child of a split cell of level l - 1; leaves are the
// existing cells that are not split.
struct Octree {
  std::array<double, 3> box{};
  Index3 roots{};
  int max_level = 0;
  std::vector<std::unordered_set<Key>> split;  // levels 0 .. max_level - 1

  std::int64_t cells(int d, int level) const { return roots[d] << level; }
  double edge(int d, int level) const { return std::ldexp(box[d] / static_cast<double>(roots[d]), -level); }
  bool is_split(int level, Key key) const { return level < max_level && split[level].count(key) > 0; }
};

// Root cells of edge a_fine * 2^k, with k chosen so that the root edge is nearest the coarse BCC edge:
// the finest level then meets the fine spacing exactly, where the physics needs it most.
Result<Octree> make_root_grid(const Scene& scene) {
  Octree tree;
  tree.box = scene.plate.size;
  const double a_fine = scene.mesh.fine_spacing * kBccEdgePerSpacing;
  const double a_coarse = scene.mesh.coarse_spacing * kBccEdgePerSpacing;
  tree.max_level = std::max(0, static_cast<int>(std::lround(std::log2(a_coarse / a_fine))));
  const double root_edge = std::ldexp(a_fine, tree.max_level);
  for (int d = 0; d < 3; ++d) {
    tree.roots[d] = std::max<std::int64_t>(1, std::llround(tree.box[d] / root_edge));
    if (tree.max_level + 1 >= kBits || (tree.roots[d] << (tree.max_level + 1)) >= kAxisLimit) {
      return Status::invalid("/mesh/fine_spacing", "the plate is more than 2^20 fine cells across along axis " +
                                                       std::to_string(d) + "; coarsen the mesh");
    }
  }
  tree.split.resize(tree.max_level);
  return tree;
}

bool coarser_than_sizing(const Octree& tree, const Scene& scene, const std::array<double, 3>& impact, int level,
                         Key key) {
  Index3 i = unpack(key);
  std::array<double, 3> closest;
  double longest = 0;
  for (int d = 0; d < 3; ++d) {
    double e = tree.edge(d, level);
    closest[d] = std::clamp(impact[d], e * static_cast<double>(i[d]), e * static_cast<double>(i[d] + 1));
    longest = std::max(longest, e);
  }
  return longest > kRefineSlack * kBccEdgePerSpacing * target_spacing(scene, closest);
}

void append_children(Key key, std::vector<Key>& out) {
  Index3 i = unpack(key);
  for (int c = 0; c < 8; ++c) out.push_back(pack({2 * i[0] + (c & 1), 2 * i[1] + ((c >> 1) & 1), 2 * i[2] + (c >> 2)}));
}

// Top-down: split every cell that is coarser than the sizing function asks.
void refine_to_sizing(Octree& tree, const Scene& scene) {
  const auto impact = impact_geometry(scene).impact_point;
  std::vector<Key> level_cells;
  for (std::int64_t k = 0; k < tree.roots[2]; ++k)
    for (std::int64_t j = 0; j < tree.roots[1]; ++j)
      for (std::int64_t i = 0; i < tree.roots[0]; ++i) level_cells.push_back(pack({i, j, k}));
  for (int level = 0; level < tree.max_level; ++level) {
    std::vector<Key> next;
    for (Key key : level_cells) {
      if (!coarser_than_sizing(tree, scene, impact, level, key)) continue;
      tree.split[level].insert(key);
      append_children(key, next);
    }
    level_cells.swap(next);
  }
}

// Splits a cell and, so that it exists, every ancestor not yet split.
void split_with_ancestors(Octree& tree, int level, Key key) {
  while (level >= 0 && tree.split[level].insert(key).second) {
    key = parent_key(key);
    --level;
  }
}

// Bottom-up 2:1 balance: a split cell of level l - 1 needs all 26 neighbours of level l - 1 to exist,
// so their parents (level l - 2) must be split. Processing levels from fine to coarse is enough,
// since balancing level l only splits cells of level l - 2 and coarser. The resulting set is the
// smallest balanced refinement, whatever the order in which a level's cells are visited.
void balance_2to1(Octree& tree) {
  for (int level = tree.max_level; level >= 2; --level) {
    const int pl = level - 1;
    std::vector<Key> parents(tree.split[pl].begin(), tree.split[pl].end());
    for (Key key : parents) {
      Index3 i = unpack(key);
      for (int n = 0; n < 27; ++n) {
        Index3 j = {i[0] + n % 3 - 1, i[1] + (n / 3) % 3 - 1, i[2] + n / 9 - 1};
        bool inside = true;
        for (int d = 0; d < 3; ++d) inside = inside && j[d] >= 0 && j[d] < tree.cells(d, pl);
        if (!inside || n == 13) continue;
        Key up = parent_key(pack(j));
        if (!tree.split[pl - 1].count(up)) split_with_ancestors(tree, pl - 1, up);
      }
    }
  }
}

// A lattice point on the integer grid, with the level of the finest leaf it belongs to (its jitter
// scale).
struct LatticePoint {
  Key key;
  int level;
  bool frozen;  // belongs to a leaf next to a leaf of another level: no jitter
};

// A leaf is a transition leaf when a face, edge or corner neighbour has another level. There the
// lattice is degenerate: a coarse centre, hanging nodes and fine corners form squares of four
// coplanar, cocircular points with an open range of empty spheres through them, so any jitter that
// breaks their plane makes a Delaunay sliver (measured: 60 slivers on the small test scene, worst
// frequency factor 50-1700, growing as the jitter shrinks). Unjittered, CGAL's symbolic
// perturbation splits each square into two triangles and the worst factor is 1.75.
bool is_transition_leaf(const Octree& tree, int level, Key key) {
  Index3 i = unpack(key);
  for (int n = 0; n < 27; ++n) {
    Index3 j = {i[0] + n % 3 - 1, i[1] + (n / 3) % 3 - 1, i[2] + n / 9 - 1};
    bool inside = true;
    for (int d = 0; d < 3; ++d) inside = inside && j[d] >= 0 && j[d] < tree.cells(d, level);
    if (!inside || n == 13) continue;
    Key other = pack(j);
    bool exists = level == 0 || tree.is_split(level - 1, parent_key(other));
    if (!exists || tree.is_split(level, other)) return true;
  }
  return false;
}

void emit_leaf(const Octree& tree, int level, Key key, std::vector<LatticePoint>& corners,
               std::vector<LatticePoint>& centres) {
  const std::int64_t s = std::int64_t{1} << (tree.max_level + 1 - level);
  const bool frozen = is_transition_leaf(tree, level, key);
  Index3 i = unpack(key);
  Index3 o = {i[0] * s, i[1] * s, i[2] * s};
  centres.push_back({pack({o[0] + s / 2, o[1] + s / 2, o[2] + s / 2}), level, frozen});
  for (int c = 0; c < 8; ++c) {
    corners.push_back({pack({o[0] + (c & 1) * s, o[1] + ((c >> 1) & 1) * s, o[2] + (c >> 2) * s}), level, frozen});
  }
}

// Leaves' corners (shared ones once, at the finest level that touches them) and centres, sorted by
// key so that the order is a function of the set alone.
std::vector<LatticePoint> lattice_points(const Octree& tree, std::int64_t* leaves) {
  std::vector<LatticePoint> corners, centres;
  std::vector<Key> level_cells;
  for (std::int64_t k = 0; k < tree.roots[2]; ++k)
    for (std::int64_t j = 0; j < tree.roots[1]; ++j)
      for (std::int64_t i = 0; i < tree.roots[0]; ++i) level_cells.push_back(pack({i, j, k}));
  for (int level = 0; level <= tree.max_level; ++level) {
    std::vector<Key> next;
    for (Key key : level_cells) {
      if (tree.is_split(level, key))
        append_children(key, next);
      else
        emit_leaf(tree, level, key, corners, centres);
    }
    level_cells.swap(next);
  }
  *leaves = static_cast<std::int64_t>(centres.size());
  std::sort(corners.begin(), corners.end(), [](const LatticePoint& a, const LatticePoint& b) { return a.key < b.key; });
  std::vector<LatticePoint> points;
  points.reserve(corners.size() / 4 + centres.size());
  for (const LatticePoint& c : corners) {
    if (points.empty() || points.back().key != c.key) points.push_back(c);
    points.back().level = std::max(points.back().level, c.level);
    points.back().frozen = points.back().frozen || c.frozen;
  }
  points.insert(points.end(), centres.begin(), centres.end());
  std::sort(points.begin(), points.end(), [](const LatticePoint& a, const LatticePoint& b) { return a.key < b.key; });
  return points;
}

// SplitMix64: a stateless, well-mixed hash, so a point's jitter depends on its key and the seed only.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double unit_interval(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53 * 2.0 - 1.0; }  // [-1, 1)

// Whether a point may move along axis d: not a transition point, and not off its box face, so that
// the hull stays the box.
bool moves_along(const Octree& tree, const LatticePoint& p, const Index3& u, int d) {
  const std::int64_t n = tree.roots[d] << (tree.max_level + 1);
  return !p.frozen && u[d] != 0 && u[d] != n;
}

// A point of the unit ball in the free axes (a disc on a box face, a segment on a box edge), drawn
// by rejection from the point's own hash stream: the jitter's length is at most 1, whatever the
// direction. A cube sample would reach sqrt(3) along its diagonals, and in a BCC lattice the flips
// to sliver-like tets start near 0.1 of the cell edge (measured), so the ball keeps more points good.
std::array<double, 3> unit_ball_sample(std::uint64_t h, const std::array<bool, 3>& free) {
  for (int attempt = 0; attempt < 32; ++attempt) {
    std::array<double, 3> v = {0, 0, 0};
    double r2 = 0;
    for (int d = 0; d < 3; ++d) {
      h = mix(h);
      if (free[d]) v[d] = unit_interval(h);
      r2 += v[d] * v[d];
    }
    if (r2 <= 1) return v;
  }
  return {0, 0, 0};  // 32 misses in a row: probability below 1e-10 even in 3-D
}

// Exact faces: lattice coordinates map to x = side * u / n, the box's ends to exactly 0 and side.
void place(const Octree& tree, const LatticePoint& p, const Scene& scene, double* lattice, double* out) {
  Index3 u = unpack(p.key);
  std::array<bool, 3> free;
  for (int d = 0; d < 3; ++d) {
    const std::int64_t n = tree.roots[d] << (tree.max_level + 1);
    lattice[d] = u[d] == n ? tree.box[d] : tree.box[d] * static_cast<double>(u[d]) / static_cast<double>(n);
    free[d] = moves_along(tree, p, u, d);
  }
  std::array<double, 3> j = unit_ball_sample(mix(p.key ^ mix(scene.mesh.seed)), free);
  for (int d = 0; d < 3; ++d) out[d] = lattice[d] + scene.mesh.jitter * tree.edge(d, p.level) * j[d];
}

}  // namespace

Result<PointSet> generate_points(const Scene& scene) {
  Result<Octree> tree = make_root_grid(scene);
  if (!tree) return tree.status();
  refine_to_sizing(*tree, scene);
  balance_2to1(*tree);
  PointSet set;
  set.levels = tree->max_level;
  std::vector<LatticePoint> lattice = lattice_points(*tree, &set.leaves);
  set.xyz.resize(3 * lattice.size());
  set.lattice_xyz.resize(3 * lattice.size());
  for (std::size_t i = 0; i < lattice.size(); ++i) {
    place(*tree, lattice[i], scene, &set.lattice_xyz[3 * i], &set.xyz[3 * i]);
    set.frozen += lattice[i].frozen;
  }
  return set;
}

}  // namespace pdsfem::mesh_detail

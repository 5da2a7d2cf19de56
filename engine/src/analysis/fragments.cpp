// Fragments by union-find over the intact dual boundaries. Deterministic: edges are joined in id
// order, the root of a set is its smallest node id, and fragments are sorted by (volume, first node).
#include "analysis/fragments.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace pdsfem::analysis {
namespace {

class DisjointSets {
 public:
  explicit DisjointSets(std::int64_t n) : parent_(static_cast<std::size_t>(n)) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  std::int64_t find(std::int64_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];  // path halving
    return x;
  }
  void join(std::int64_t a, std::int64_t b) {
    a = find(a), b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent_[b] = a;  // the smaller id stays the root
  }

 private:
  std::vector<std::int64_t> parent_;
};

bool on_wall(const model::Model& m, std::int64_t node) {
  return std::abs(m.position[3 * node + 2] - m.box[2]) <= 1e-9 * m.box[2];
}

bool on_top(const model::Model& m, std::int64_t node) {
  return std::abs(m.position[3 * node + 1] - m.box[1]) <= 1e-9 * m.box[1];
}

}  // namespace

std::vector<double> cell_volumes(const model::Model& model) {
  std::vector<double> v(static_cast<std::size_t>(model.nodes), 0.0);
  for (std::size_t t = 0; t < model.tets.size(); ++t)
    for (int k = 0; k < 4; ++k) v[model.tets[t][k]] += model.grad[t].volume / 4.0;
  return v;
}

Fragments find_fragments(const model::Model& model, const std::vector<std::uint8_t>& broken) {
  DisjointSets sets(model.nodes);
  for (std::size_t e = 0; e < model.edges.size(); ++e)
    if (!broken[e]) sets.join(model.edges[e][0], model.edges[e][1]);

  const std::vector<double> volume = cell_volumes(model);
  std::vector<std::int32_t> root_index(static_cast<std::size_t>(model.nodes), -1);
  std::vector<Fragment> found;
  std::vector<std::int32_t> label(static_cast<std::size_t>(model.nodes));
  for (std::int64_t n = 0; n < model.nodes; ++n) {
    const std::int64_t r = sets.find(n);
    if (root_index[r] < 0) {
      root_index[r] = static_cast<std::int32_t>(found.size());
      Fragment f;
      f.first_node = n;  // nodes are visited in id order, so the first seen is the smallest
      for (int i = 0; i < 3; ++i) f.lo[i] = f.hi[i] = model.position[3 * n + i];
      found.push_back(f);
    }
    Fragment& f = found[root_index[r]];
    label[n] = root_index[r];
    f.nodes += 1;
    f.volume += volume[n];
    f.mass += model.mass[n];
    for (int i = 0; i < 3; ++i) {
      f.lo[i] = std::min(f.lo[i], model.position[3 * n + i]);
      f.hi[i] = std::max(f.hi[i], model.position[3 * n + i]);
    }
    f.touches_chipping_wall = f.touches_chipping_wall || on_wall(model, n);
    f.touches_top_face = f.touches_top_face || on_top(model, n);
  }

  std::vector<std::int32_t> order(found.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    if (found[a].volume != found[b].volume) return found[a].volume > found[b].volume;
    return found[a].first_node < found[b].first_node;
  });
  std::vector<std::int32_t> rank(found.size());
  Fragments out;
  for (std::size_t i = 0; i < order.size(); ++i) {
    rank[order[i]] = static_cast<std::int32_t>(i);
    out.list.push_back(found[order[i]]);
  }
  out.component.resize(label.size());
  for (std::size_t n = 0; n < label.size(); ++n) out.component[n] = rank[label[n]];
  return out;
}

Chip find_chip(const model::Model& model, const std::vector<std::uint8_t>& broken, const Fragments& fragments,
               double min_volume) {
  Chip chip;
  for (std::size_t i = 1; i < fragments.list.size(); ++i) {
    const Fragment& f = fragments.list[i];
    if (!f.touches_chipping_wall || !f.touches_top_face || f.volume < min_volume) continue;
    chip.pieces += 1;
    if (chip.fragment < 0) chip.fragment = static_cast<int>(i);  // the list is sorted: the largest
  }
  if (chip.fragment < 0) return chip;
  const Fragment& f = fragments.list[chip.fragment];
  chip.exists = true;
  chip.volume = f.volume, chip.mass = f.mass, chip.lo = f.lo, chip.hi = f.hi;

  // The scar's outline: crack-surface points on the wall between the chip and the rest. A facet
  // point lies on the wall when all the nodes it averages do: the edge midpoint when both ends do,
  // a face centroid when the face's three corners do (the tet centroid never does).
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  auto add = [&](double x, double y) {
    lo[0] = std::min(lo[0], x), hi[0] = std::max(hi[0], x);
    lo[1] = std::min(lo[1], y), hi[1] = std::max(hi[1], y);
  };
  const auto& c = fragments.component;
  for (std::size_t e = 0; e < model.edges.size(); ++e) {
    const std::int32_t a = model.edges[e][0], b = model.edges[e][1];
    if (!broken[e] || (c[a] == chip.fragment) == (c[b] == chip.fragment)) continue;
    if (!on_wall(model, a) || !on_wall(model, b)) continue;
    add(0.5 * (model.position[3 * a] + model.position[3 * b]),
        0.5 * (model.position[3 * a + 1] + model.position[3 * b + 1]));
    for (std::int64_t s = model.edge_facet_begin[e]; s < model.edge_facet_begin[e + 1]; ++s) {
      const auto& tet = model.tets[model.edge_facets[s] / 6];
      for (int k = 0; k < 4; ++k) {
        const std::int32_t n = tet[k];
        if (n == a || n == b || !on_wall(model, n)) continue;
        double x = 0, y = 0;
        for (std::int32_t p : {a, b, n}) x += model.position[3 * p] / 3, y += model.position[3 * p + 1] / 3;
        add(x, y);
      }
    }
  }
  if (hi[0] < lo[0]) {  // no outline found (a chip that is all wall): its particles' extent
    lo[0] = f.lo[0], hi[0] = f.hi[0], lo[1] = f.lo[1], hi[1] = f.hi[1];
  }
  chip.width = hi[0] - lo[0];
  chip.height = hi[1] - lo[1];
  return chip;
}

}  // namespace pdsfem::analysis

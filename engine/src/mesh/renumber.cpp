// Node and tet order for locality: nodes follow a Hilbert curve, whose consecutive points are always
// neighbours in space (a Morton curve jumps at every octant boundary), so a tet's nodes sit close
// together in the arrays; tets then follow their lowest node, so a sweep over tets walks the nodes
// nearly in order. Ties are broken by the old index, so the result is a function of the input only.
#include "mesh/renumber.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace pdsfem::mesh_detail {

// Skilling's transform ("Programming the Hilbert curve", AIP Conf. Proc. 707, 2004): turns axis
// coordinates into the "transposed" Hilbert index, whose bits interleaved give the index.
std::uint64_t hilbert_index(std::uint32_t x, std::uint32_t y, std::uint32_t z, int bits) {
  std::uint32_t X[3] = {x, y, z};
  const std::uint32_t top = 1u << (bits - 1);
  for (std::uint32_t q = top; q > 1; q >>= 1) {
    const std::uint32_t p = q - 1;
    for (int i = 0; i < 3; ++i) {
      if (X[i] & q) {
        X[0] ^= p;
      } else {
        std::uint32_t t = (X[0] ^ X[i]) & p;
        X[0] ^= t;
        X[i] ^= t;
      }
    }
  }
  for (int i = 1; i < 3; ++i) X[i] ^= X[i - 1];
  std::uint32_t t = 0;
  for (std::uint32_t q = top; q > 1; q >>= 1)
    if (X[2] & q) t ^= q - 1;
  for (auto& v : X) v ^= t;
  std::uint64_t key = 0;
  for (int b = bits - 1; b >= 0; --b)
    for (int i = 0; i < 3; ++i) key = (key << 1) | ((X[i] >> b) & 1u);
  return key;
}

namespace {

constexpr int kHilbertBits = 21;

// New id of every old node: rank along the curve. One scale for all axes keeps the curve undistorted.
std::vector<std::int32_t> hilbert_order(const Mesh& mesh) {
  const std::size_t n = mesh.x.size();
  const double side = std::max({mesh.box[0], mesh.box[1], mesh.box[2]});
  const double scale = static_cast<double>((1u << kHilbertBits) - 1) / side;
  auto q = [&](double v) {
    return static_cast<std::uint32_t>(std::clamp(v * scale, 0.0, static_cast<double>((1u << kHilbertBits) - 1)));
  };
  std::vector<std::pair<std::uint64_t, std::int32_t>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) {
    keyed[i] = {hilbert_index(q(mesh.x[i]), q(mesh.y[i]), q(mesh.z[i]), kHilbertBits), static_cast<std::int32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::int32_t> new_id(n);
  for (std::size_t r = 0; r < n; ++r) new_id[keyed[r].second] = static_cast<std::int32_t>(r);
  return new_id;
}

void permute_nodes(Mesh& mesh, const std::vector<std::int32_t>& new_id) {
  for (std::vector<double>* c : {&mesh.x, &mesh.y, &mesh.z}) {
    std::vector<double> moved(c->size());
    for (std::size_t i = 0; i < c->size(); ++i) moved[new_id[i]] = (*c)[i];
    c->swap(moved);
  }
}

// Ascending ids, then the last two swapped if the sort was an odd permutation: an even permutation
// of a tet's nodes keeps its orientation.
std::array<std::int32_t, 4> lowest_first(std::array<std::int32_t, 4> t) {
  bool odd = false;
  for (int i = 1; i < 4; ++i)
    for (int j = i; j > 0 && t[j - 1] > t[j]; --j) {
      std::swap(t[j - 1], t[j]);
      odd = !odd;
    }
  if (odd) std::swap(t[2], t[3]);
  return t;
}

bool by_sorted_ids(const std::array<std::int32_t, 4>& a, const std::array<std::int32_t, 4>& b) {
  auto key = [](const std::array<std::int32_t, 4>& t) {
    return std::array<std::int32_t, 4>{t[0], t[1], std::min(t[2], t[3]), std::max(t[2], t[3])};
  };
  return key(a) < key(b);
}

}  // namespace

void renumber_for_locality(Mesh& mesh) {
  std::vector<std::int32_t> new_id = hilbert_order(mesh);
  permute_nodes(mesh, new_id);
  for (auto& t : mesh.tets) t = lowest_first({new_id[t[0]], new_id[t[1]], new_id[t[2]], new_id[t[3]]});
  std::sort(mesh.tets.begin(), mesh.tets.end(), by_sorted_ids);
}

}  // namespace pdsfem::mesh_detail

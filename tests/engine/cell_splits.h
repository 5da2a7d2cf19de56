// How far a broken set splits the mesh's cells, counted from the tets' own corners and the
// boundaries' node pairs rather than the engine's tet-edge slots (so a test of the engine's
// fracture.branching rules does not read them through the lookup they use).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "model/model.h"

namespace pdsfem::testing {

struct CellSplits {
  std::int64_t closed_faces = 0;    // faces with all three edges broken: three crack facets meet along a line
  std::int64_t shattered_tets = 0;  // tets with all six edges broken: four particles cut apart within one
  std::int64_t tets_one_short = 0;  // tets with five of their six edges broken
};

inline CellSplits cell_splits(const model::Model& m, const std::vector<std::uint8_t>& broken) {
  std::set<std::pair<std::int32_t, std::int32_t>> cut;
  for (std::size_t e = 0; e < broken.size(); ++e)
    if (broken[e]) cut.insert(std::minmax(m.edges[e][0], m.edges[e][1]));
  auto is_cut = [&](std::int32_t a, std::int32_t b) { return cut.count(std::minmax(a, b)) > 0; };
  std::set<std::array<std::int32_t, 3>> closed;
  CellSplits out;
  for (const auto& tet : m.tets) {
    int pairs = 0;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) pairs += is_cut(tet[a], tet[b]);
    out.shattered_tets += pairs == 6;
    out.tets_one_short += pairs == 5;
    for (int skip = 0; skip < 4; ++skip) {  // the face opposite corner `skip`
      std::array<std::int32_t, 3> f{};
      for (int c = 0, k = 0; c < 4; ++c)
        if (c != skip) f[k++] = tet[c];
      std::sort(f.begin(), f.end());
      if (is_cut(f[0], f[1]) && is_cut(f[1], f[2]) && is_cut(f[0], f[2])) closed.insert(f);
    }
  }
  out.closed_faces = static_cast<std::int64_t>(closed.size());
  return out;
}

}  // namespace pdsfem::testing

// A thread-count-independent order for the force sweep. Node ids follow a space-filling curve, so
// consecutive ids are neighbours. Level-l blocks hold 2^(shift + l) consecutive ids; a tet belongs
// to the lowest level whose block holds all four of its nodes. Blocks of one level share no node,
// so they run in parallel without atomics, and every node receives its tets' forces in the same
// order (by level, then by tet) whatever the number of threads. The same split serves a future
// MPI decomposition: level 0 is interior work, higher levels the boundary.
#include "model/block_schedule.h"

#include <algorithm>
#include <numeric>

namespace pdsfem::model {

BlockSchedule schedule_tets(std::vector<std::array<std::int32_t, 4>>& tets, std::int64_t nodes,
                            std::vector<std::int64_t>& order, int block_shift) {
  auto level_of = [&](const std::array<std::int32_t, 4>& t) {
    int level = 0;
    auto lo = std::min({t[0], t[1], t[2], t[3]}), hi = std::max({t[0], t[1], t[2], t[3]});
    while ((lo >> (block_shift + level)) != (hi >> (block_shift + level))) ++level;
    return level;
  };
  const std::int64_t n = static_cast<std::int64_t>(tets.size());
  std::vector<int> level(n);
  std::vector<std::int64_t> block(n);
  int max_level = 0;
  for (std::int64_t t = 0; t < n; ++t) {
    level[t] = level_of(tets[t]);
    block[t] = tets[t][0] >> (block_shift + level[t]);
    max_level = std::max(max_level, level[t]);
  }
  order.resize(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::int64_t a, std::int64_t b) {
    return level[a] != level[b] ? level[a] < level[b] : block[a] < block[b];
  });
  std::vector<std::array<std::int32_t, 4>> sorted(n);
  for (std::int64_t i = 0; i < n; ++i) sorted[i] = tets[order[i]];
  tets.swap(sorted);

  BlockSchedule schedule;
  schedule.block_shift = block_shift;
  schedule.level_block_begin.assign(max_level + 1, {});
  for (std::int64_t i = 0; i < n; ++i) {
    std::int64_t t = order[i];
    auto& begins = schedule.level_block_begin[level[t]];
    bool new_block = i == 0 || level[order[i - 1]] != level[t] || block[order[i - 1]] != block[t];
    if (new_block) begins.push_back(i);
  }
  // Close each level's last block with the first tet of the next level.
  std::int64_t end = n;
  for (int l = max_level; l >= 0; --l) {
    auto& begins = schedule.level_block_begin[l];
    if (begins.empty()) {
      begins.push_back(end);
    } else {
      std::int64_t first = begins.front();
      begins.push_back(end);
      end = first;
    }
  }
  (void)nodes;
  return schedule;
}

}  // namespace pdsfem::model

// A run split over ranks cuts the nodes into contiguous ranges in rank order: rank r owns
// [ranges[r], ranges[r + 1]) (parallel::node_ranges). Here so that the layers below the
// decomposition (the fracture stage's ownership of a boundary) ask which rank owns a node the same
// way. Where a rank asks only whether it owns a node, the hot loops test ranges[r] <= node <
// ranges[r + 1] directly (Fracture::owns, Decomposition::node_begin/end): the same rule.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace pdsfem::model {

inline int owner_of(const std::vector<std::int64_t>& ranges, std::int64_t node) {
  return static_cast<int>(std::upper_bound(ranges.begin(), ranges.end(), node) - ranges.begin()) - 1;
}

}  // namespace pdsfem::model

// A run split over ranks cuts the nodes into contiguous ranges in rank order: rank r owns
// [ranges[r], ranges[r + 1]) (parallel/decomposition.h). Here so that the layers below the
// decomposition (the fracture stage's ownership of a boundary) ask the same question the same way.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace pdsfem::model {

inline int owner_of(const std::vector<std::int64_t>& ranges, std::int64_t node) {
  return static_cast<int>(std::upper_bound(ranges.begin(), ranges.end(), node) - ranges.begin()) - 1;
}

}  // namespace pdsfem::model

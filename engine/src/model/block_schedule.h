// Deterministic parallel schedule of the tets; see the .cpp.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "model/model.h"

namespace pdsfem::model {

// Reorders `tets` into schedule order and returns the schedule; order[i] is the input index of the
// tet now at position i. Tets keep their relative order within a block.
BlockSchedule schedule_tets(std::vector<std::array<std::int32_t, 4>>& tets, std::int64_t nodes,
                            std::vector<std::int64_t>& order, int block_shift = 12);

}  // namespace pdsfem::model

// The resolution guard: whether a run's cracks stayed in the cells the scene meant to resolve
// them. A crack that runs into the graded region is drawn by cells several times coarser than the
// fine spacing, whose strength and path are those of a coarser mesh, so every result says how much
// of its crack lies there.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "model/model.h"

namespace pdsfem::analysis {

struct ResolutionGuard {
  double fine_spacing = 0;          // m, the scene's mesh.fine_spacing
  double coarse_factor = 1.5;       // a cell is coarse beyond this many fine spacings
  double coarse_crack_share = 0;    // share of the broken area on boundaries with a coarse cell
  double coarsest_broken_cell = 0;  // m, largest (cell volume)^(1/3) of a broken boundary's nodes
  bool under_resolved = false;      // coarse_crack_share above max_coarse_share
  double max_coarse_share = 0.01;
};

ResolutionGuard resolution_guard(const model::Model& model, const std::vector<std::uint8_t>& broken,
                                 double fine_spacing);

nlohmann::json resolution_guard_to_json(const ResolutionGuard& g);

}  // namespace pdsfem::analysis

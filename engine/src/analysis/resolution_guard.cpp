// Cell size of a boundary = the larger (cell volume)^(1/3) of its two particles, the study's
// "average nodal distance" measured locally.
#include "analysis/resolution_guard.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "analysis/fragments.h"

namespace pdsfem::analysis {

ResolutionGuard resolution_guard(const model::Model& model, const std::vector<std::uint8_t>& broken,
                                 double fine_spacing) {
  ResolutionGuard g;
  g.fine_spacing = fine_spacing;
  const std::vector<double> volume = cell_volumes(model);
  double area = 0, coarse = 0;
  for (std::size_t e = 0; e < model.edges.size(); ++e) {
    if (!broken[e]) continue;
    const double size = std::cbrt(std::max(volume[model.edges[e][0]], volume[model.edges[e][1]]));
    g.coarsest_broken_cell = std::max(g.coarsest_broken_cell, size);
    area += model.edge_area[e];
    if (size > g.coarse_factor * fine_spacing) coarse += model.edge_area[e];
  }
  g.coarse_crack_share = area > 0 ? coarse / area : 0;
  g.under_resolved = g.coarse_crack_share > g.max_coarse_share;
  return g;
}

nlohmann::json resolution_guard_to_json(const ResolutionGuard& g) {
  nlohmann::json out = {{"fine_spacing", g.fine_spacing},
                        {"coarse_factor", g.coarse_factor},
                        {"coarse_crack_share", g.coarse_crack_share},
                        {"coarsest_broken_cell", g.coarsest_broken_cell},
                        {"max_coarse_share", g.max_coarse_share},
                        {"under_resolved", g.under_resolved},
                        {"warning", nullptr}};
  if (g.under_resolved) {
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "%.1f%% of the crack area lies in cells coarser than %.2g x mesh.fine_spacing (coarsest %.3g m): the "
                  "cracks ran into the graded region; enlarge mesh.fine_radius",
                  100 * g.coarse_crack_share, g.coarse_factor, g.coarsest_broken_cell);
    out["warning"] = msg;
  }
  return out;
}

}  // namespace pdsfem::analysis

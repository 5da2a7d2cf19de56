// Dual facets (the "Voronoi boundaries" of PDS-FEM) of the barycentric dual; see the .cpp.
#pragma once

#include "model/model.h"

namespace pdsfem::model {

// Area vectors (oriented from the edge's first local node to its second) and areas of the six
// facets of one tet.
void tet_facets(const std::array<std::array<double, 3>, 4>& corners, const TetGradient& grad,
                std::array<std::array<double, 3>, 6>& vectors, std::array<double, 6>& areas);

// Fills the model's facet and edge arrays from its tets and positions.
void build_dual(Model& model);

}  // namespace pdsfem::model

// Test fixture: a model of a structured (Kuhn) box mesh, with helpers to choose its supports.
#pragma once

#include <array>
#include <cmath>

#include "model/model.h"
#include "pdsfem/mesh.h"
#include "pdsfem/scene.h"

namespace pdsfem::testing {

// The box with the study's supports applied by build_model.
inline model::Model box_model(std::array<double, 3> box, std::array<int, 3> cells, const Scene& scene = {}) {
  return model::build_model(scene, structured_box_mesh(box, cells));
}

// Frees every degree of freedom, then fixes component `axis` of nodes on the faces normal to
// each axis listed in `roller_axes` (rollers: the normal displacement is zero there).
inline void set_rollers(model::Model& m, std::initializer_list<int> roller_axes) {
  for (std::int64_t n = 0; n < m.nodes; ++n)
    for (int i = 0; i < 3; ++i) m.inverse_mass_dof[3 * n + i] = 1.0 / m.mass[n];
  for (int axis : roller_axes)
    for (std::int64_t n = 0; n < m.nodes; ++n) {
      double p = m.position[3 * n + axis];
      if (std::abs(p) < 1e-12 * m.box[axis] || std::abs(p - m.box[axis]) < 1e-12 * m.box[axis])
        m.inverse_mass_dof[3 * n + axis] = 0;
    }
}

}  // namespace pdsfem::testing

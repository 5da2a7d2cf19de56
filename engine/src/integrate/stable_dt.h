// The stable time step of the model: omega_max from the element eigenproblems with lumped mass
// (an upper bound of the assembled one), and the assembled omega_max by power iteration for
// checking that bound on small meshes.
#pragma once

#include "model/model.h"

namespace pdsfem::integrate {

struct ElementFrequency {
  double omega_max = 0;      // rad/s, max over tets
  std::int64_t tet = -1;     // the tet that sets it
  double omega_regular = 0;  // rad/s of a regular tet with the mesh's median edge, for reference
};

ElementFrequency element_frequency(const model::Model& m);

// Largest eigenfrequency of M^-1 K on the free dofs, by power iteration (rad/s).
double assembled_frequency(const model::Model& m, int iterations);

}  // namespace pdsfem::integrate

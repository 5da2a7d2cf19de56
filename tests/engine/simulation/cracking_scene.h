// The small cracking impact the whole-run tests share: the 25 um sphere at 300 m/s, 5 um from the
// chipping wall of a small plate, graded mesh of 1 um spacing around the impact point. The default
// criterion breaks a few hundred boundaries in its 20 ns.
#pragma once

#include <cstdlib>

#include "pdsfem/scene.h"

namespace pdsfem::testing {

inline Scene cracking_scene() {
  Scene s;
  s.name = "cracking";
  s.plate.size = {40e-6, 30e-6, 30e-6};
  s.impactor.velocity = 300;
  s.impactor.edge_distance = 5e-6;
  s.mesh.fine_spacing = 1.0e-6;
  s.mesh.coarse_spacing = 6e-6;
  s.mesh.fine_radius = 8e-6;
  s.mesh.grading = 0.3;
  s.time.end_time = 20e-9;
  if (const char* t = std::getenv("PDSFEM_FRACTURE_END_TIME")) s.time.end_time = std::atof(t);
  if (const char* v = std::getenv("PDSFEM_FRACTURE_VELOCITY")) s.impactor.velocity = std::atof(v);
  return s;
}

}  // namespace pdsfem::testing

// Fragments of a broken plate: the connected components of particles joined by intact dual
// boundaries, the main body (the largest by volume) and the pieces detached from it, and the chip
// (a detached piece touching the chipping wall z = Z) with the size of its scar on that wall.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "model/model.h"

namespace pdsfem::analysis {

struct Fragment {
  std::int64_t nodes = 0;              // particles
  std::int64_t first_node = 0;         // smallest node id (a stable name of the fragment)
  double volume = 0;                   // m^3, sum of the particles' cell volumes (V/4 per tet corner)
  double mass = 0;                     // kg
  std::array<double, 3> lo{}, hi{};    // m, bounding box of the particles' reference positions
  bool touches_chipping_wall = false;  // holds a particle on z = Z
  bool touches_top_face = false;       // holds a particle on the impacted face y = Y
};

struct Fragments {
  // Component of every node: an index into `list`. list[0] is the main body; the rest are the
  // detached fragments, largest volume first (ties: smallest first_node). Same input, same output.
  std::vector<std::int32_t> component;
  std::vector<Fragment> list;
};

// Union-find over the intact boundaries (broken[edge] == 0). broken has one entry per model edge.
Fragments find_fragments(const model::Model& model, const std::vector<std::uint8_t>& broken);

// A chip and its scar on the chipping wall (the study's Fig. 14): W along the edge (x extent), H
// down the wall (y extent), both measured on the crack line where the chip's crack surface meets
// the wall z = Z.
struct Chip {
  bool exists = false;
  int fragment = -1;        // index into Fragments::list
  std::int64_t pieces = 0;  // detached fragments that qualify as chips
  double volume = 0, mass = 0;
  double width = 0, height = 0;  // m (W, H)
  std::array<double, 3> lo{}, hi{};
};

// The largest detached fragment of at least `min_volume` (m^3) that carries part of the top face
// and part of the chipping wall z = Z (a conchoidal chip breaks off the edge between them).
Chip find_chip(const model::Model& model, const std::vector<std::uint8_t>& broken, const Fragments& fragments,
               double min_volume);

// Cell volume of every node (m^3): a quarter of each tet around it.
std::vector<double> cell_volumes(const model::Model& model);

}  // namespace pdsfem::analysis

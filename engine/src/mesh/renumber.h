// Renumbering of a mesh for memory locality. Internal to the mesh layer.
#pragma once

#include "pdsfem/mesh.h"

namespace pdsfem::mesh_detail {

// Position of a point along a 3-D Hilbert curve of `bits` bits an axis (bits <= 21).
std::uint64_t hilbert_index(std::uint32_t x, std::uint32_t y, std::uint32_t z, int bits);

// Renumbers the nodes along a Hilbert curve through the box, then writes each tet with its lowest
// node first (orientation kept) and sorts the tets by their node ids (Mesh.tets contract).
void renumber_for_locality(Mesh& mesh);

}  // namespace pdsfem::mesh_detail

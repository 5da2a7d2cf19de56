// A uniform tet mesh of a box without CGAL: each cell of a grid is split into the six Kuhn
// tetrahedra that share its main diagonal. Neighbouring cells split their common faces the same way,
// so the mesh conforms. Used by tests that need a mesh whose every tet is known.
#include <stdexcept>

#include "pdsfem/mesh.h"

namespace pdsfem {

Mesh structured_box_mesh(std::array<double, 3> box, std::array<int, 3> cells) {
  const int nx = cells[0], ny = cells[1], nz = cells[2];
  if (nx < 1 || ny < 1 || nz < 1) throw std::invalid_argument("structured_box_mesh: cells must be >= 1");
  Mesh mesh;
  mesh.box = box;
  auto id = [&](int i, int j, int k) { return static_cast<std::int32_t>((k * (ny + 1) + j) * (nx + 1) + i); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        mesh.x.push_back(box[0] * i / nx);
        mesh.y.push_back(box[1] * j / ny);
        mesh.z.push_back(box[2] * k / nz);
      }
  // The six paths from corner 000 to corner 111 along the axes, one tet each.
  static const int kPaths[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& path : kPaths) {
          int c[3] = {i, j, k};
          std::array<std::int32_t, 4> t;
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[path[s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          // Odd permutations of the axes give negatively oriented tets: swap two nodes.
          bool odd = (path[0] == 0 && path[1] == 2) || (path[0] == 1 && path[1] == 0) || (path[0] == 2 && path[1] == 1);
          if (odd) std::swap(t[2], t[3]);
          mesh.tets.push_back(t);
        }
  return mesh;
}

}  // namespace pdsfem

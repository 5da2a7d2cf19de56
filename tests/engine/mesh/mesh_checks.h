// Checks shared by the mesh generators' tests: bitwise equality and the hull being the box.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

#include "pdsfem/mesh.h"

namespace pdsfem::testing {

inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The two meshes' node coordinates are the same, bit for bit.
inline bool same_coordinates(const Mesh& a, const Mesh& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}

inline double signed_volume(const Mesh& m, const std::array<std::int32_t, 4>& t) {
  double u[3] = {m.x[t[1]] - m.x[t[0]], m.y[t[1]] - m.y[t[0]], m.z[t[1]] - m.z[t[0]]};
  double v[3] = {m.x[t[2]] - m.x[t[0]], m.y[t[2]] - m.y[t[0]], m.z[t[2]] - m.z[t[0]]};
  double w[3] = {m.x[t[3]] - m.x[t[0]], m.y[t[3]] - m.y[t[0]], m.z[t[3]] - m.z[t[0]]};
  return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
          u[2] * (v[0] * w[1] - v[1] * w[0])) /
         6;
}

// Every box corner is a node, every face holds more than 50 nodes exactly on it, no node lies
// outside the box, and the tets' volumes sum to the box's.
inline void expect_hull_is_the_box(const Mesh& m) {
  const std::vector<double>* c[3] = {&m.x, &m.y, &m.z};
  for (int corner = 0; corner < 8; ++corner) {
    bool found = false;
    for (std::size_t i = 0; i < m.x.size() && !found; ++i) {
      found = true;
      for (int d = 0; d < 3; ++d) found = found && (*c[d])[i] == ((corner >> d) & 1 ? m.box[d] : 0.0);
    }
    EXPECT_TRUE(found) << "box corner " << corner << " is not a node";
  }
  for (int d = 0; d < 3; ++d) {
    auto [lo, hi] = std::minmax_element(c[d]->begin(), c[d]->end());
    EXPECT_EQ(*lo, 0.0);
    EXPECT_EQ(*hi, m.box[d]);
    for (double side : {0.0, m.box[d]}) EXPECT_GT(std::count(c[d]->begin(), c[d]->end(), side), 50);
  }
  double volume = 0;
  for (const auto& t : m.tets) volume += signed_volume(m, t);
  EXPECT_NEAR(volume / (m.box[0] * m.box[1] * m.box[2]), 1.0, 1e-12);
}

}  // namespace pdsfem::testing

// Four doubles in vector lanes (GCC vector extensions: AVX2 in a caller's avx2 clone, pairs of SSE2
// otherwise), for the fracture stage's stress pass, which handles four tets at a time (griffith.cpp;
// the force sweep, elastic_force.cpp, has its own lanes of four or eight). Each lane does exactly the scalar
// arithmetic (the engine is built with -ffp-contract=off), so a lane's bits are the scalar code's.
#pragma once

#include <cmath>
#include <cstdint>

#pragma GCC diagnostic ignored "-Wpsabi"  // Lanes never cross a call: every user is always_inline

namespace pdsfem::physics::lanes4 {

typedef double Lanes __attribute__((vector_size(32)));
typedef std::int64_t LaneMask __attribute__((vector_size(32)));

__attribute__((always_inline)) inline Lanes lanes(double a, double b, double c, double d) { return Lanes{a, b, c, d}; }
__attribute__((always_inline)) inline Lanes lanes_of(double x) { return Lanes{x, x, x, x}; }
__attribute__((always_inline)) inline Lanes lanes_abs(Lanes x) { return x < 0 ? -x : x; }
__attribute__((always_inline)) inline Lanes lanes_max(Lanes a, Lanes b) { return a < b ? b : a; }  // std::max
__attribute__((always_inline)) inline Lanes lanes_sqrt(Lanes x) {
  return Lanes{std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3])};
}

}  // namespace pdsfem::physics::lanes4

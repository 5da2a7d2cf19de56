// The elastic force sweep: per tet, the displacement gradient H = sum_a u_a (x) g_a, the stress
// sigma = lambda tr(H) I + mu (H + H^T), and the nodal forces f_a = -V sigma g_a, scattered in the
// block schedule's order. This is the hot loop of the solver; it reads 96 bytes of tet data and
// gathers four nodes' displacements per tet.
#include "physics/elastic_force.h"

#include <omp.h>

#include <atomic>
#include <cstring>

#include "physics/ordered_sum.h"

#pragma GCC diagnostic ignored "-Wpsabi"  // Lanes never cross a call: every user is always_inline
// (GCC reports the ABI note at the end of the file, so the pragma cannot be scoped to the template)

namespace pdsfem::physics {
namespace {

struct TetKinematics {
  double h[9];  // displacement gradient, row-major: h[3 i + j] = d u_i / d x_j
};

inline void displacement_gradient(const model::TetGradient& g, const std::array<std::int32_t, 4>& t, const double* u,
                                  double h[9]) {
  const double* u0 = u + 3 * t[0];
  for (int i = 0; i < 9; ++i) h[i] = 0;
  for (int a = 0; a < 3; ++a) {
    const double* ua = u + 3 * t[a + 1];
    const double du[3] = {ua[0] - u0[0], ua[1] - u0[1], ua[2] - u0[2]};
    const double* ga = g.g + 3 * a;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) h[3 * i + j] += du[i] * ga[j];
  }
}

inline void stress_of(const model::Material& mat, const double h[9], double s[9]) {
  const double tr = h[0] + h[4] + h[8];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s[3 * i + j] = mat.mu * (h[3 * i + j] + h[3 * j + i]);
  s[0] += mat.lambda * tr;
  s[4] += mat.lambda * tr;
  s[8] += mat.lambda * tr;
}

// f[3 a + i] on local node a from the stress s: f_a = -V s g_a for a = 1, 2, 3, and
// f_0 = -(f_1 + f_2 + f_3), subtracted in that order.
inline void forces_of_stress(const model::TetGradient& g, const double s[9], double f[12]) {
  for (int i = 0; i < 3; ++i) f[i] = 0;
  for (int a = 0; a < 3; ++a) {
    const double* ga = g.g + 3 * a;
    for (int i = 0; i < 3; ++i) {
      const double fi = -g.volume * (s[3 * i] * ga[0] + s[3 * i + 1] * ga[1] + s[3 * i + 2] * ga[2]);
      f[3 * (a + 1) + i] = fi;
      f[i] -= fi;
    }
  }
}

__attribute__((always_inline)) inline void tet_forces(const model::Model& m, std::int64_t t, const double* u, double* f,
                                                      double* energy) {
  const auto& tet = m.tets[t];
  const auto& g = m.grad[t];
  double h[9], s[9];
  displacement_gradient(g, tet, u, h);
  stress_of(m.material, h, s);
  if (energy) {
    double w = 0;  // tet_strain_energy's arithmetic
    for (int i = 0; i < 9; ++i) w += s[i] * h[i];
    energy[t] = 0.5 * g.volume * w;
  }
  double fn[12];
  forces_of_stress(g, s, fn);
  for (int a = 0; a < 4; ++a)
    for (int i = 0; i < 3; ++i) f[3 * tet[a] + i] += fn[3 * a + i];
}

// N tets at a time in vector lanes (GCC vector extensions): four in the AVX2 and default clones, eight where
// the CPU has AVX-512. Each lane does exactly the scalar tet_forces arithmetic (the engine is built
// with -ffp-contract=off), and the lanes' forces are scattered one tet after another in tet order,
// so the bits equal the scalar sweep's whatever N.
template <int N>
struct LaneWidth {
  typedef double Lanes __attribute__((vector_size(8 * N)));
};

template <int N>
__attribute__((always_inline)) inline void tet_forces_xn(const model::Model& m, std::int64_t t, const double* u,
                                                         double* f, double* energy) {
  using Lanes = typename LaneWidth<N>::Lanes;
  const std::array<std::int32_t, 4>* tet = &m.tets[t];
  const model::TetGradient* g = &m.grad[t];
  auto gather = [](auto value_of) __attribute__((always_inline)) {  // lane k: tet t + k's value
    if constexpr (N == 8) {
      typedef double Half __attribute__((vector_size(32)));
      const Half lo = {value_of(0), value_of(1), value_of(2), value_of(3)};
      const Half hi = {value_of(4), value_of(5), value_of(6), value_of(7)};
      return __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7);
    } else {
      return Lanes{value_of(0), value_of(1), value_of(2), value_of(3)};
    }
  };
  Lanes h[9];
  for (int i = 0; i < 9; ++i) h[i] = Lanes{};
  Lanes u0[3];
  for (int i = 0; i < 3; ++i) u0[i] = gather([&](int k) { return u[3 * tet[k][0] + i]; });
  Lanes ga[3][3];
  for (int a = 0; a < 3; ++a) {
    Lanes du[3];
    for (int i = 0; i < 3; ++i) du[i] = gather([&](int k) { return u[3 * tet[k][a + 1] + i]; }) - u0[i];
    for (int j = 0; j < 3; ++j) ga[a][j] = gather([&](int k) { return g[k].g[3 * a + j]; });
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) h[3 * i + j] += du[i] * ga[a][j];
  }
  const Lanes tr = h[0] + h[4] + h[8];
  Lanes sg[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) sg[3 * i + j] = m.material.mu * (h[3 * i + j] + h[3 * j + i]);
  sg[0] += m.material.lambda * tr;
  sg[4] += m.material.lambda * tr;
  sg[8] += m.material.lambda * tr;
  const Lanes volume = gather([&](int k) { return g[k].volume; });
  if (energy) {
    Lanes w = {};  // tet_strain_energy's arithmetic, lane by lane
    for (int i = 0; i < 9; ++i) w += sg[i] * h[i];
    const Lanes e = 0.5 * volume * w;
    for (int k = 0; k < N; ++k) energy[t + k] = e[k];
  }
  Lanes fa[3][3], f0[3] = {};
  for (int a = 0; a < 3; ++a)
    for (int i = 0; i < 3; ++i) {
      fa[a][i] = -volume * (sg[3 * i] * ga[a][0] + sg[3 * i + 1] * ga[a][1] + sg[3 * i + 2] * ga[a][2]);
      f0[i] -= fa[a][i];
    }
  for (int k = 0; k < N; ++k) {
    for (int a = 0; a < 3; ++a) {
      double* out = f + 3 * tet[k][a + 1];
      for (int i = 0; i < 3; ++i) out[i] += fa[a][i][k];
    }
    double* out0 = f + 3 * tet[k][0];
    for (int i = 0; i < 3; ++i) out0[i] += f0[i][k];
  }
}

__attribute__((target_clones("avx2", "default"))) void sweep_block_x4(const model::Model& m, std::int64_t begin,
                                                                      std::int64_t end, const double* u, double* f,
                                                                      double* energy) {
  std::int64_t t = begin;
  for (; t + 4 <= end; t += 4) tet_forces_xn<4>(m, t, u, f, energy);
  for (; t < end; ++t) tet_forces(m, t, u, f, energy);
}

// Exactly the features cpu_has_avx512 checks; no FMA in the ISA, so no contraction could change a bit
// even without -ffp-contract=off.
__attribute__((target("avx512f,avx512vl,avx512dq,avx512bw"))) void sweep_block_x8(const model::Model& m,
                                                                                  std::int64_t begin, std::int64_t end,
                                                                                  const double* u, double* f,
                                                                                  double* energy) {
  std::int64_t t = begin;
  for (; t + 8 <= end; t += 8) tet_forces_xn<8>(m, t, u, f, energy);
  for (; t + 4 <= end; t += 4) tet_forces_xn<4>(m, t, u, f, energy);
  for (; t < end; ++t) tet_forces(m, t, u, f, energy);
}

bool cpu_has_avx512() {
  static const bool has = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
                          __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw");
  return has;
}

// The lane group the sweep takes: 8 where the CPU allows, unless set_force_sweep_lanes chose 4.
std::atomic<int> g_lanes{0};  // 0: not chosen, the CPU's widest

int lanes_in_use() {
  const int chosen = g_lanes.load(std::memory_order_relaxed);
  return chosen != 0 ? chosen : (cpu_has_avx512() ? 8 : 4);
}

void sweep_block(const model::Model& m, std::int64_t begin, std::int64_t end, const double* u, double* f,
                 double* energy) {
  if (lanes_in_use() == 8)
    sweep_block_x8(m, begin, end, u, f, energy);
  else
    sweep_block_x4(m, begin, end, u, f, energy);
}

void sweep(const model::Model& m, const double* u, double* f, double* energy) {
  const std::int64_t n3 = 3 * m.nodes;
#pragma omp for schedule(static)
  for (std::int64_t i = 0; i < n3; ++i) f[i] = 0;
  for (const auto& begins : m.schedule.level_block_begin) {
    const std::int64_t blocks = static_cast<std::int64_t>(begins.size()) - 1;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t b = 0; b < blocks; ++b) sweep_block(m, begins[b], begins[b + 1], u, f, energy);
  }
}

void sweep_subset(const model::Model& m, const model::ScheduleSubset& part, const double* u, double* f,
                  double* energy) {
  const std::int64_t zero_runs = static_cast<std::int64_t>(part.node_runs.size());
#pragma omp for schedule(static)
  for (std::int64_t r = 0; r < zero_runs; ++r)
    std::memset(f + 3 * part.node_runs[r][0], 0, 3 * (part.node_runs[r][1] - part.node_runs[r][0]) * sizeof(double));
  for (const auto& begins : part.level_block_run_begin) {
    const std::int64_t blocks = static_cast<std::int64_t>(begins.size()) - 1;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t b = 0; b < blocks; ++b)
      for (std::int64_t r = begins[b]; r < begins[b + 1]; ++r)
        sweep_block(m, part.runs[r][0], part.runs[r][1], u, f, energy);
  }
}

}  // namespace

int force_sweep_lanes() { return lanes_in_use(); }

bool set_force_sweep_lanes(int lanes) {
  if (lanes != 0 && lanes != 4 && !(lanes == 8 && cpu_has_avx512())) return false;
  g_lanes.store(lanes, std::memory_order_relaxed);
  return true;
}

void elastic_forces_of(const model::Model& m, const model::ScheduleSubset& part, const double* u, double* f,
                       double* tet_energy) {
  if (omp_in_parallel() || m.nodes < 10000) {
    sweep_subset(m, part, u, f, tet_energy);
  } else {
#pragma omp parallel
    sweep_subset(m, part, u, f, tet_energy);
  }
}

void elastic_forces_scalar(const model::Model& m, const double* u, double* f) {
  for (std::int64_t i = 0; i < 3 * m.nodes; ++i) f[i] = 0;
  for (const auto& begins : m.schedule.level_block_begin)
    for (std::size_t b = 0; b + 1 < begins.size(); ++b)
      for (std::int64_t t = begins[b]; t < begins[b + 1]; ++t) tet_forces(m, t, u, f, nullptr);
}

void elastic_forces(const model::Model& m, const double* u, double* f, double* tet_energy) {
  // Small models run on one thread: a parallel region costs more than their sweep.
  if (omp_in_parallel() || m.nodes < 10000) {
    sweep(m, u, f, tet_energy);
  } else {
#pragma omp parallel
    sweep(m, u, f, tet_energy);
  }
}

void tet_nodal_forces(const model::Material& mat, const model::TetGradient& g, const double u[12], double f[12]) {
  constexpr std::array<std::int32_t, 4> kLocal = {0, 1, 2, 3};
  double h[9], s[9];
  displacement_gradient(g, kLocal, u, h);
  stress_of(mat, h, s);
  forces_of_stress(g, s, f);
}

void tet_strain(const model::Model& m, std::int64_t t, const double* u, double eps[6]) {
  double h[9];
  displacement_gradient(m.grad[t], m.tets[t], u, h);
  eps[0] = h[0];
  eps[1] = h[4];
  eps[2] = h[8];
  eps[3] = h[5] + h[7];
  eps[4] = h[2] + h[6];
  eps[5] = h[1] + h[3];
}

double tet_strain_energy(const model::Model& m, std::int64_t t, const double* u) {
  double h[9], s[9];
  displacement_gradient(m.grad[t], m.tets[t], u, h);
  stress_of(m.material, h, s);
  double w = 0;
  for (int i = 0; i < 9; ++i) w += s[i] * h[i];
  return 0.5 * m.grad[t].volume * w;
}

double strain_energy(const model::Model& m, const double* u) {
  return ordered_sum(static_cast<std::int64_t>(m.tets.size()),
                     [&](std::int64_t t) { return tet_strain_energy(m, t, u); });
}

double strain_energy_of(const model::Model& m, const double* tet_energy) {
  return ordered_sum(static_cast<std::int64_t>(m.tets.size()), [&](std::int64_t t) { return tet_energy[t]; });
}

}  // namespace pdsfem::physics

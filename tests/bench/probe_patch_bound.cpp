// How much tighter Irons' bound gets over patches of tets than over single tets (diagnostic probe
// for the speed issue's dt target; docs/stability.md, "Patches of tets").
//
//   build/bin/probe_patch_bound [--mesh cube|table2] [--nodes-per-patch K] [--rounds R] [--threads T]
//
// The engine's bound (mass_split_bound.h) is max_t lambda_max(M_t^-1 K_t) over a balanced split of
// every node's mass among its tets. The same argument holds for any partition of the tets into
// patches P with the node masses split among the patches: lambda_max(M^-1 K) <= max_P
// lambda_max(M_P^-1 K_P). The patches here are the tets whose lowest node id falls in the same run
// of K consecutive ids (the ids follow the Hilbert order, so a run is a compact cluster). Round 0
// gives each patch the sum of its tets' balanced shares, so its value is a mediant of theirs and
// never above the tet bound; each later round moves every node's mass among its patches in
// proportion to share x lambda_P, as the engine's balancing does among tets. Each patch's value
// is a dense eigensolve of M_P^-1/2 K_P M_P^-1/2. Prints, per round, the bound over the assembled
// omega_max (power iteration, 4000 iterations) and the round's time. The values carry no rounding
// pad: this measures how tight such a bound could be, it is not one the engine takes dt from.
//   cube:   bench_stability's 30 um cube at 2 um with the default jitter 0.15 (3,925 nodes)
//   table2: the Table 2 cell phi 25 um, d = 1 um at 0.75 um graded to 8 um (40,891 nodes)
#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "graded_scene.h"
#include "integrate/element_operator.h"
#include "integrate/mass_split_bound.h"
#include "integrate/stable_dt.h"
#include "machine.h"
#include "model/model.h"
#include "pdsfem/mesh.h"

namespace {

namespace integ = pdsfem::integrate;

pdsfem::Scene table2_cell() {
  pdsfem::Scene s;
  s.impactor.diameter = 25e-6;
  s.impactor.edge_distance = 1e-6;
  s.plate.size = {150e-6, 150e-6, 60e-6};
  s.mesh.fine_spacing = 0.75e-6;
  s.mesh.coarse_spacing = 8e-6;
  s.mesh.fine_radius = 20e-6;
  s.mesh.grading = 0.3;
  return s;
}

// One patch: its tets' stiffness assembled densely over its nodes, and its share of each node's mass.
struct Patch {
  std::vector<std::int32_t> nodes;
  Eigen::MatrixXd stiffness;  // 3 x nodes square
  std::vector<double> share;  // kg, per node of `nodes`
  double lambda = 0;          // rad^2/s^2, with the current shares
};

std::vector<Patch> make_patches(const pdsfem::model::Model& m, const integ::MassSplitBound& split, int per_patch) {
  const std::int64_t nt = static_cast<std::int64_t>(m.tets.size());
  std::vector<std::vector<std::int64_t>> tets((m.nodes + per_patch - 1) / per_patch);
  for (std::int64_t t = 0; t < nt; ++t)
    tets[*std::min_element(m.tets[t].begin(), m.tets[t].end()) / per_patch].push_back(t);
  const integ::Voigt6 d = integ::voigt_stiffness(m.material);
  std::vector<Patch> out;
  std::vector<int> local(m.nodes, -1);
  for (const auto& list : tets) {
    if (list.empty()) continue;
    Patch p;
    for (std::int64_t t : list)
      for (std::int32_t n : m.tets[t])
        if (local[n] < 0) local[n] = static_cast<int>(p.nodes.size()), p.nodes.push_back(n);
    const int dofs = 3 * static_cast<int>(p.nodes.size());
    p.stiffness = Eigen::MatrixXd::Zero(dofs, dofs);
    p.share.assign(p.nodes.size(), 0.0);
    for (std::int64_t t : list) {
      const integ::VoigtB b = integ::voigt_b(m.grad[t]);
      const Eigen::Matrix<double, 12, 12> k = m.grad[t].volume * b.transpose() * d * b;
      for (int a = 0; a < 4; ++a) {
        const int la = local[m.tets[t][a]];
        p.share[la] += split.share(t, a);
        for (int c = 0; c < 4; ++c)
          p.stiffness.block<3, 3>(3 * la, 3 * local[m.tets[t][c]]) += k.block<3, 3>(3 * a, 3 * c);
      }
    }
    for (std::int32_t n : p.nodes) local[n] = -1;
    out.push_back(std::move(p));
  }
  return out;
}

double patch_eigenvalue(const Patch& p) {
  const Eigen::Index dofs = p.stiffness.rows();
  Eigen::VectorXd s(dofs);
  for (Eigen::Index i = 0; i < dofs; ++i) s(i) = 1 / std::sqrt(p.share[i / 3]);
  const Eigen::MatrixXd a = s.asDiagonal() * p.stiffness * s.asDiagonal();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a, Eigen::EigenvaluesOnly).eigenvalues()(dofs - 1);
}

}  // namespace

int main(int argc, char** argv) {
  std::string mesh_name = "cube";
  int per_patch = 16, rounds = 12, threads = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--mesh")) {
      mesh_name = argv[i + 1];
    } else if (!std::strcmp(argv[i], "--nodes-per-patch")) {
      per_patch = std::atoi(argv[i + 1]);
    } else if (!std::strcmp(argv[i], "--rounds")) {
      rounds = std::atoi(argv[i + 1]);
    } else if (!std::strcmp(argv[i], "--threads")) {
      threads = std::atoi(argv[i + 1]);
    } else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 1;
    }
  }
  if ((mesh_name != "cube" && mesh_name != "table2") || per_patch < 1 || rounds < 0) {
    std::fprintf(stderr,
                 "usage: probe_patch_bound [--mesh cube|table2] [--nodes-per-patch K >= 1] [--rounds R >= 0] "
                 "[--threads T]\n");
    return 1;
  }
  if (threads > 0) omp_set_num_threads(threads);
  std::printf("machine: %s, %u hardware threads; run threads %d\n", pdsfem::bench::cpu_model().c_str(),
              pdsfem::bench::cores(), omp_get_max_threads());
  const pdsfem::Scene scene = mesh_name == "cube" ? pdsfem::bench::jittered_cube_scene(0.15, 1) : table2_cell();
  auto mesh = pdsfem::build_mesh(scene, nullptr);
  if (!mesh) {
    std::fprintf(stderr, "%s\n", mesh.status().to_string().c_str());
    return 1;
  }
  const pdsfem::model::Model m = pdsfem::model::build_model(scene, *mesh);
  const auto split = integ::MassSplitBound::balanced(m);
  const double assembled = integ::assembled_frequency(m, 4000);
  std::printf("%s: %lld nodes, %zu tets; assembled omega_max %.4e rad/s; tet bound %.4e (x%.4f)\n", mesh_name.c_str(),
              static_cast<long long>(m.nodes), m.tets.size(), assembled, split.omega_max(),
              split.omega_max() / assembled);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Patch> patches = make_patches(m, split, per_patch);
  std::size_t largest = 0;
  for (const Patch& p : patches) largest = std::max(largest, 3 * p.nodes.size());
  std::printf("%zu patches of %d node ids each, up to %zu dofs (set-up %.2f s)\n", patches.size(), per_patch, largest,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  std::vector<double> mass(m.nodes, 0.0), weight(m.nodes);
  for (const Patch& p : patches)
    for (std::size_t i = 0; i < p.nodes.size(); ++i) mass[p.nodes[i]] += p.share[i];
  const std::int64_t count = static_cast<std::int64_t>(patches.size());
  for (int round = 0; round <= rounds; ++round) {
    const auto r0 = std::chrono::steady_clock::now();
    double top = 0;
#pragma omp parallel for schedule(dynamic) reduction(max : top)
    for (std::int64_t i = 0; i < count; ++i) {
      patches[i].lambda = patch_eigenvalue(patches[i]);
      top = std::max(top, patches[i].lambda);
    }
    std::printf("round %2d: bound %.4e rad/s, x%.4f the assembled; %.2f s\n", round, std::sqrt(top),
                std::sqrt(top) / assembled,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count());
    // Each node's mass among its patches in proportion to share x lambda_P (the engine's update).
    std::fill(weight.begin(), weight.end(), 0.0);
    for (const Patch& p : patches)
      for (std::size_t i = 0; i < p.nodes.size(); ++i) weight[p.nodes[i]] += p.share[i] * p.lambda;
    for (Patch& p : patches)
      for (std::size_t i = 0; i < p.nodes.size(); ++i)
        p.share[i] = mass[p.nodes[i]] * (p.share[i] * p.lambda) / weight[p.nodes[i]];
  }
  return 0;
}

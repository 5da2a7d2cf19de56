// build_mesh: the mesh layer's pipeline as a sequence of named, timed stages: points, Delaunay,
// hull repair, renumbering, quality check (the lattice generator), or the isotropic mesher in place
// of the first two. Each stage is a function of its input only, so the same scene gives the same
// mesh, bit for bit.
#include <chrono>
#include <cstdio>
#include <string>

#include "mesh/delaunay.h"
#include "mesh/isotropic_mesh.h"
#include "mesh/point_set.h"
#include "mesh/quality.h"
#include "mesh/renumber.h"
#include "pdsfem/mesh.h"

namespace pdsfem {
namespace {

// Tets whose frequency factor exceeds this send their nodes back to the lattice. Unjittered, the
// graded lattice's worst factor is 1.75; jittered, good tets stay below about 1.5-2.5 (measured), so
// 2.5 only catches the flipped, sliver-like ones.
constexpr double kRepairFrequencyFactor = 2.5;
constexpr int kSliverRepairRounds = 8;

class Stopwatch {
 public:
  double lap() {
    auto now = std::chrono::steady_clock::now();
    double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

Mesh unpack_mesh(const Scene& scene, const std::vector<double>& xyz, std::vector<std::array<std::int32_t, 4>> tets) {
  Mesh mesh;
  mesh.box = scene.plate.size;
  const std::size_t n = xyz.size() / 3;
  mesh.x.resize(n);
  mesh.y.resize(n);
  mesh.z.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    mesh.x[i] = xyz[3 * i];
    mesh.y[i] = xyz[3 * i + 1];
    mesh.z[i] = xyz[3 * i + 2];
  }
  mesh.tets = std::move(tets);
  return mesh;
}

Status check_time_step_cost(const Scene& scene, const MeshQuality& q) {
  if (q.max_frequency_factor <= kMaxFrequencyFactor) return Status::ok();
  const bool lattice = scene.mesh.generator == MeshGenerator::kLattice;
  char text[240];
  std::snprintf(
      text, sizeof text, "the worst tet cuts the stable time step by %.3g, more than the limit %.3g; %s",
      q.max_frequency_factor, kMaxFrequencyFactor,
      lattice ? "lower mesh.jitter" : "the isotropic mesher could not shape it; try mesh.generator \"lattice\"");
  return Status::invalid(lattice ? "/mesh/jitter" : "/mesh/generator", text);
}

// The lattice generator's points and their Delaunay tets, slivers sent back to the lattice.
Result<Mesh> mesh_on_the_lattice(const Scene& scene, MeshStats& st, Stopwatch& clock) {
  Result<mesh_detail::PointSet> points = mesh_detail::generate_points(scene);
  if (!points) return points.status();
  st.octree_levels = points->levels;
  st.seconds_points = clock.lap();

  mesh_detail::SliverRepair repair;
  repair.fallback_xyz = &points->lattice_xyz;
  repair.max_rounds = kSliverRepairRounds;
  repair.is_bad = [](const std::vector<double>& xyz, const mesh_detail::Tet& t) {
    return mesh_detail::frequency_factor(xyz, t) > kRepairFrequencyFactor;
  };
  auto dt = mesh_detail::delaunay_tets(points->xyz, repair);
  if (!dt) return dt.status();
  st.repaired_nodes = dt->moved;
  st.repair_rounds = dt->repair_rounds;
  st.frozen_nodes = points->frozen;
  Mesh mesh = unpack_mesh(scene, points->xyz, std::move(dt->tets));
  st.seconds_delaunay = clock.lap();
  return mesh;
}

// The isotropic mesher's nodes and tets at once; its time counts as the Delaunay stage's.
Result<Mesh> mesh_isotropically(const Scene& scene, MeshStats& st, Stopwatch& clock) {
  st.seconds_points = clock.lap();
  auto made = mesh_detail::isotropic_mesh(scene);
  if (!made) return made.status();
  Mesh mesh = unpack_mesh(scene, made->xyz, std::move(made->tets));
  st.seconds_delaunay = clock.lap();
  return mesh;
}

}  // namespace

Result<Mesh> build_mesh(const Scene& scene, MeshStats* stats) {
  Status valid = validate_scene(scene);
  if (!valid) return valid;
  MeshStats local;
  MeshStats& st = stats ? *stats : local;
  st = MeshStats{};
  st.estimated_nodes = estimate_node_count(scene);
  Stopwatch clock;

  Result<Mesh> made = scene.mesh.generator == MeshGenerator::kLattice ? mesh_on_the_lattice(scene, st, clock)
                                                                      : mesh_isotropically(scene, st, clock);
  if (!made) return made.status();
  Mesh mesh = std::move(*made);

  st.flat_hull_tets_removed = mesh_detail::remove_flat_hull_tets(mesh);
  mesh_detail::renumber_for_locality(mesh);
  st.seconds_renumber = clock.lap();

  st.quality = measure_quality(mesh);
  st.seconds_quality = clock.lap();
  st.nodes = mesh.node_count();
  st.tets = mesh.tet_count();
  Status cost = check_time_step_cost(scene, st.quality);
  if (!cost) return cost;
  return mesh;
}

}  // namespace pdsfem

// `pdsfem mesh SCENE.json`: builds the scene's mesh and prints its statistics as one JSON object
// (node and tet counts, the estimate they are compared with, quality, stage timings), so a user can
// size a scene, and a script can check a mesh, without running it.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "pdsfem/mesh.h"
#include "pdsfem/scene.h"

namespace pdsfem::cli {
namespace {

nlohmann::json quality_json(const MeshQuality& q) {
  return {{"min_dihedral_deg", q.min_dihedral_deg},
          {"max_dihedral_deg", q.max_dihedral_deg},
          {"min_radius_ratio", q.min_radius_ratio},
          {"mean_radius_ratio", q.mean_radius_ratio},
          {"min_volume", q.min_volume},
          {"slivers", q.slivers},
          {"sliver_radius_ratio", kSliverRadiusRatio},
          {"min_edge", q.min_edge},
          {"max_edge", q.max_edge},
          {"max_frequency_factor", q.max_frequency_factor},
          {"max_frequency_factor_limit", kMaxFrequencyFactor},
          {"dt_ratio", q.dt_ratio}};
}

nlohmann::json stats_json(const Scene& scene, const MeshStats& s) {
  return {{"scene", scene.name},
          {"nodes", s.nodes},
          {"tets", s.tets},
          {"estimate_node_count", s.estimated_nodes},
          {"octree_levels", s.octree_levels},
          {"flat_hull_tets_removed", s.flat_hull_tets_removed},
          {"frozen_nodes", s.frozen_nodes},
          {"repaired_nodes", s.repaired_nodes},
          {"repair_rounds", s.repair_rounds},
          {"quality", quality_json(s.quality)},
          {"seconds",
           {{"points", s.seconds_points},
            {"delaunay", s.seconds_delaunay},
            {"renumber", s.seconds_renumber},
            {"quality", s.seconds_quality}}}};
}

void print_error(const std::string& path, const Status& status) {
  std::fprintf(stderr, "%s: error at %s: %s\n", path.c_str(), status.field().empty() ? "/" : status.field().c_str(),
               status.message().c_str());
}

}  // namespace

int mesh_command(int argc, char** argv) {
  CLI::App app{"Build a scene's mesh and print its statistics as JSON", "pdsfem mesh"};
  std::string path;
  app.add_option("SCENE", path, "scene JSON")->required();
  CLI11_PARSE(app, argc, argv);

  Result<Scene> scene = scene_from_file(path);
  if (!scene) {
    print_error(path, scene.status());
    return scene.status().exit_code();
  }
  MeshStats stats;
  Result<Mesh> mesh = build_mesh(*scene, &stats);
  if (!mesh) {
    print_error(path, mesh.status());
    // The statistics of a refused mesh still tell the user why.
    if (stats.tets > 0) std::printf("%s\n", stats_json(*scene, stats).dump(2).c_str());
    return mesh.status().exit_code();
  }
  std::printf("%s\n", stats_json(*scene, stats).dump(2).c_str());
  return 0;
}

}  // namespace pdsfem::cli

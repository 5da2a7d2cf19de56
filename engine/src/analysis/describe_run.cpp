#include "analysis/describe_run.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "analysis/crack_facets.h"
#include "analysis/morphology.h"
#include "io/crack_surface.h"
#include "model/model.h"
#include "pdsfem/mesh.h"
#include "pdsfem/scene.h"
#include "pdsfem/version.h"

namespace pdsfem::analysis {

Result<nlohmann::json> describe_run(const std::string& dir) {
  const std::string cracks_path = dir + "/cracks.h5";
  // The crack file first: it is what a folder without a finished run lacks, and it is cheap.
  Result<io::CrackSurfaceRecord> record = io::read_crack_surface_record(cracks_path);
  if (!record) return record.status();
  const std::string scene_path = dir + "/scene.json";
  if (!std::filesystem::is_regular_file(scene_path))
    return Status::invalid("RUN_DIR", scene_path + " cannot be read: not a finished run's folder");
  Result<Scene> scene = scene_from_file(scene_path);
  if (!scene)
    return Status(scene.status().code(), scene_path + ": " + scene.status().message(), scene.status().field());
  Result<Mesh> mesh = build_mesh(*scene);
  if (!mesh) return mesh.status();
  const model::Model model = model::build_model(*scene, *mesh);

  const auto mismatch = [&](const std::string& what) {
    return Status::corrupt(cracks_path + " does not belong to " + dir + "/scene.json's mesh: " + what);
  };
  if (record->box != model.box) return mismatch("another plate box");
  if (record->broken_boundaries != static_cast<std::int64_t>(record->edges.size()))
    return mismatch("its broken_boundaries attribute is not its count of distinct /edge ids");
  std::vector<std::uint8_t> broken(model.edges.size(), 0);
  double area = 0;
  for (std::int64_t e : record->edges) {
    if (e < 0 || e >= static_cast<std::int64_t>(model.edges.size()))
      return mismatch("edge id " + std::to_string(e) + " outside the mesh's " + std::to_string(model.edges.size()) +
                      " boundaries");
    broken[static_cast<std::size_t>(e)] = 1;
    area += model.edge_area[static_cast<std::size_t>(e)];
  }
  // The same sum, in the same (edge id) order, as the writer's: a different mesh of the same box
  // with enough boundaries would pass the id test and fail this one.
  if (std::abs(area - record->broken_area) > 1e-12 * std::abs(record->broken_area))
    return mismatch("the broken boundaries' area differs from its broken_area attribute");

  nlohmann::json recorded_version = nullptr;
  std::ifstream result_file(dir + "/result.json");
  if (result_file) {
    const nlohmann::json result = nlohmann::json::parse(result_file, nullptr, false);
    if (result.is_object() && result.contains("engine_version")) recorded_version = result["engine_version"];
  }
  return nlohmann::json{{"run", dir},
                        {"engine_version", engine_version()},
                        {"recorded_engine_version", recorded_version},
                        {"morphology", morphology_to_json(analyse_morphology(model, broken, impact_frame(*scene)))}};
}

}  // namespace pdsfem::analysis

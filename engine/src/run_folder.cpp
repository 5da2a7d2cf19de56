// The public face of a run's folder (pdsfem/run_folder.h) over the io and analysis layers.
#include "pdsfem/run_folder.h"

#include "analysis/describe_run.h"
#include "analysis/run_artifacts.h"
#include "io/atomic_file.h"

namespace pdsfem {

Status write_run_scene(const std::string& dir, const Scene& scene) {
  Status st = io::make_directories(dir);
  if (st) st = io::write_file_atomically(dir + "/scene.json", scene_to_json(scene).dump(2) + "\n");
  return st;
}

Result<nlohmann::json> draw_pending_pictures(const std::string& dir) { return analysis::draw_pending_pictures(dir); }

Result<nlohmann::json> describe_run(const std::string& dir) { return analysis::describe_run(dir); }

}  // namespace pdsfem

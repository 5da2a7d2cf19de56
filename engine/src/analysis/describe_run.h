// Describes a finished run's cracks again under this engine's morphology rules, without rerunning
// it: the scene's model is rebuilt from DIR/scene.json (the mesher gives the same bits for the same
// scene) and the broken set read back from DIR/cracks.h5. A rule changed since the run was made
// can so be applied to runs that took hours, and compared with what their result.json recorded.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "pdsfem/status.h"

namespace pdsfem::analysis {

// {"run", "engine_version" (this engine's), "recorded_engine_version" (result.json's, null when it
// has none), "morphology"}. Refuses a folder whose cracks.h5 does not belong to its scene's model
// (another box, an edge id outside the mesh, another broken area): the mesh would not be the run's.
Result<nlohmann::json> describe_run(const std::string& dir);

}  // namespace pdsfem::analysis

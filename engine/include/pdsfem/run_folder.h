// A run's folder, for the programs built on the engine (the command line, the daemon): writing the
// scene a run starts from, and drawing the pictures that a run left pending.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "pdsfem/scene.h"
#include "pdsfem/status.h"

namespace pdsfem {

// Creates `dir` (and its parents) and writes the scene's canonical JSON to dir/scene.json,
// atomically, so that `run --resume dir` finds the scene the run started from.
Status write_run_scene(const std::string& dir, const Scene& scene);

// Draws the pictures of a finished run whose result.json has them "pending" (a run started with
// defer_pictures) and rewrites result.json atomically with the outcome, which it returns. Pictures
// in any other state are left as they are: they are never drawn twice.
Result<nlohmann::json> draw_pending_pictures(const std::string& dir);

// Describes a finished run's cracks again under this engine's morphology rules: rebuilds the
// scene's model from dir/scene.json and reads the broken set back from dir/cracks.h5. Returns
// {"run", "engine_version", "recorded_engine_version", "morphology"}; result.json is not touched.
// A cracks.h5 that does not belong to the scene's mesh is refused as corrupt.
Result<nlohmann::json> describe_run(const std::string& dir);

}  // namespace pdsfem

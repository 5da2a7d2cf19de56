// What a finished run leaves in its folder besides the histories: the crack surface files, the
// result document and the pictures. The pictures are drawn by engine/scripts/render_run.py in a
// child process (/usr/bin/python3 with matplotlib and h5py); when Python or a package is missing
// or the script fails, the run still succeeds and result.json["pictures"] says why there are none.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/model.h"
#include "pdsfem/scene.h"
#include "pdsfem/status.h"

namespace pdsfem::analysis {

struct PicturesOutcome {
  // "written", "skipped" (not asked for, or no Python/package), "failed", or "pending" (deferred to
  // `pdsfem render`)
  std::string status;
  std::string reason;              // empty when written
  std::vector<std::string> files;  // paths relative to the run folder
  std::string script;              // the renderer used
  double seconds = 0;
};
nlohmann::json pictures_to_json(const PicturesOutcome& p);

// The renderer script: $PDSFEM_RENDER_SCRIPT, else <executable dir>/../share/pdsfem/render_run.py
// (an install), else the source tree's engine/scripts/render_run.py (a build tree), else the
// configured install prefix's copy. Empty when none exists.
std::string render_script_path();

// Runs the renderer on `run_dir` ($PDSFEM_PYTHON or /usr/bin/python3); its output goes to
// run_dir/pictures/render.log.
PicturesOutcome render_pictures(const std::string& run_dir);

// Writes DIR/cracks.h5 and cracks.xdmf, then DIR/result.json (`result` plus "pictures"), then,
// when the scene asks for pictures, draws them and rewrites result.json with their outcome; with
// `defer_pictures` it leaves them "pending" for draw_pending_pictures.
Status write_run_artifacts(const std::string& dir, const model::Model& model, const std::vector<std::uint8_t>& broken,
                           const Scene& scene, nlohmann::json result, bool defer_pictures = false);

// Draws the pictures of a finished run whose result.json has them "pending", and rewrites
// result.json (atomically) with the outcome, which it returns. A run whose pictures are anything
// but pending is left as it is and its outcome returned: pictures are never drawn twice.
Result<nlohmann::json> draw_pending_pictures(const std::string& dir);

}  // namespace pdsfem::analysis

// `pdsfem describe RUN_DIR`: describes a finished run's cracks again under this engine's morphology
// rules, without rerunning it, and prints {"run", "engine_version", "recorded_engine_version",
// "morphology"} as one JSON object. It rebuilds the scene's mesh (minutes for the largest meshes)
// and reads the broken set from cracks.h5; result.json is not touched, so a rule changed since the
// run can be compared with what the run recorded. Exit status: 0; 2 not a finished run's folder (no
// scene.json or cracks.h5) or a bad scene; 1 a cracks.h5 that is not HDF5, not this format, or not
// the scene's mesh's.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "commands.h"
#include "pdsfem/run_folder.h"

namespace pdsfem::cli {

int describe_command(int argc, char** argv) {
  CLI::App app{"Describe a finished run's cracks again under this engine's morphology rules", "pdsfem describe"};
  std::string dir;
  app.add_option("RUN_DIR", dir, "the run folder (holds scene.json and cracks.h5)")->required();
  CLI11_PARSE(app, argc, argv);
  Result<nlohmann::json> description = describe_run(dir);
  if (!description) return report_error(description.status());
  // A folder name need not be UTF-8; JSON must be, so such bytes print as U+FFFD.
  std::printf("%s\n", description->dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  return 0;
}

}  // namespace pdsfem::cli

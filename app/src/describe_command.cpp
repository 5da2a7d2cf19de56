// `pdsfem describe RUN_DIR`: describes a finished run's cracks again under this engine's morphology
// rules, without rerunning it, and prints {"run", "engine_version", "recorded_engine_version",
// "morphology"} as one JSON object. It rebuilds the scene's mesh (minutes for the largest meshes)
// and reads the broken set from cracks.h5; result.json is not touched, so a rule changed since the
// run can be compared with what the run recorded. Exit status: 0, 2 not a finished run's folder or
// a bad scene, 1 a cracks.h5 that is not the scene's mesh's.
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
  std::printf("%s\n", description->dump(2).c_str());
  return 0;
}

}  // namespace pdsfem::cli

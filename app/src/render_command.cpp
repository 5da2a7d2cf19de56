// `pdsfem render RUN_DIR`: draws the pictures a run left pending (`pdsfem run --defer-pictures`),
// rewrites its result.json with their outcome and prints that outcome as one JSON line. A run
// whose pictures are not pending is left alone: its outcome is printed and nothing is drawn.
// Exit status: 0 drawn or skipped (no Python or package: the outcome says why), 1 failed, 2 not a
// run folder.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "pdsfem/run_folder.h"
#include "commands.h"

namespace pdsfem::cli {

int render_command(int argc, char** argv) {
  CLI::App app{"Draw the pictures a finished run left pending", "pdsfem render"};
  std::string dir;
  app.add_option("RUN_DIR", dir, "the run folder (holds result.json)")->required();
  CLI11_PARSE(app, argc, argv);
  Result<nlohmann::json> outcome = draw_pending_pictures(dir);
  if (!outcome) return report_error(outcome.status());
  std::printf("%s\n", outcome->dump().c_str());
  return outcome->value("status", "") == "failed" ? 1 : 0;
}

}  // namespace pdsfem::cli

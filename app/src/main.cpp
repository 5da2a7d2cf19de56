// `pdsfem COMMAND ...`: the engine commands (run, render, describe, validate, mesh) and the service commands (serve
// and its HTTP clients). Commands parse their own options.
#include <cstdio>
#include <cstring>
#include <string>

#include "commands.h"
#include "pdsfem/version.h"
#include "pdsfem_service/commands.h"

namespace {

void usage(std::FILE* out) {
  std::fputs(
      "usage: pdsfem COMMAND [options]\n"
      "  run SCENE.json --out DIR [--threads N] [--progress bar|json|none]\n"
      "  run --resume DIR [--threads N] [--progress bar|json|none]\n"
      "  render DIR                         draw the pictures a run left pending (--defer-pictures)\n"
      "  describe DIR                       describe a finished run's cracks under this engine's rules\n"
      "  validate FILE.json [--expand]      check a scene or a campaign\n"
      "  mesh SCENE.json                    build the mesh and print its statistics\n"
      "  serve [--data DIR] [--bind ADDR] [--port N] [--jobs N] [--threads-per-job N]\n"
      "  submit CAMPAIGN.json | status [ID] | results [FILTERS] [--csv] | cancel ID\n"
      "run `pdsfem COMMAND --help` for a command's options\n",
      out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  std::string command = argv[1];
  // Each command sees argv[0] = "pdsfem COMMAND" and its own arguments.
  int sub_argc = argc - 1;
  char** sub_argv = argv + 1;
  if (command == "run") return pdsfem::cli::run_command(sub_argc, sub_argv);
  if (command == "render") return pdsfem::cli::render_command(sub_argc, sub_argv);
  if (command == "describe") return pdsfem::cli::describe_command(sub_argc, sub_argv);
  if (command == "validate") return pdsfem::cli::validate_command(sub_argc, sub_argv);
  if (command == "mesh") return pdsfem::cli::mesh_command(sub_argc, sub_argv);
  if (command == "--version") {
    std::printf("pdsfem %s\n", pdsfem::engine_version());
    return 0;
  }
  int status = pdsfem::service::run_command(command, sub_argc, sub_argv);
  if (status >= 0) return status;
  std::fprintf(stderr, "pdsfem: unknown command '%s'\n", command.c_str());
  usage(stderr);
  return 2;
}

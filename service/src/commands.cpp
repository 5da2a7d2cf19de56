// Dispatch of the service commands. Each command lives in its own file.
#include "pdsfem_service/commands.h"

namespace pdsfem::service {

int run_command(const std::string& name, int argc, char** argv) {
  (void)name;
  (void)argc;
  (void)argv;
  return -1;
}

}  // namespace pdsfem::service

// Dispatch of the service commands by name. Each command lives in its own file and parses its own
// options; argv[0] is "pdsfem COMMAND".
#include "pdsfem_service/commands.h"

#include <cstring>

#include "service_commands.h"

namespace pdsfem::service {

int run_command(const std::string& name, int argc, char** argv) {
  struct Entry {
    const char* name;
    int (*run)(int, char**);
  };
  static const Entry kCommands[] = {
      {"validate-campaign", validate_campaign_command},
      {"serve", serve_command},
      {"submit", submit_command},
      {"status", status_command},
      {"results", results_command},
      {"cancel", cancel_command},
  };
  for (const Entry& entry : kCommands) {
    if (name == entry.name) return entry.run(argc, argv);
  }
  return -1;
}

}  // namespace pdsfem::service

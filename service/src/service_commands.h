// The service's commands, one file each; commands.cpp dispatches to them by name. Each returns
// the process exit status (0 success, 2 bad input or a request the daemon refused, 1 other
// failures).
#pragma once

namespace pdsfem::service {

int validate_campaign_command(int argc, char** argv);
int serve_command(int argc, char** argv);
int submit_command(int argc, char** argv);
int status_command(int argc, char** argv);
int results_command(int argc, char** argv);
int cancel_command(int argc, char** argv);

}  // namespace pdsfem::service

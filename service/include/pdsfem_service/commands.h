// The daemon and client commands of the `pdsfem` command line (serve, submit, status, results,
// cancel) and campaign validation. The command-line front end hands them argv unchanged.
#pragma once

#include <string>

namespace pdsfem::service {

// Runs `name` if it is a service command and returns its exit status; returns -1 when `name`
// is not one of them.
int run_command(const std::string& name, int argc, char** argv);

}  // namespace pdsfem::service

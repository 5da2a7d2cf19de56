// The engine's commands of `pdsfem`. Each returns the process exit status: 0 success, 2 bad input,
// 1 other failures, 3 interrupted with state saved.
#pragma once

namespace pdsfem::cli {

int validate_command(int argc, char** argv);
int mesh_command(int argc, char** argv);
int run_command(int argc, char** argv);
int render_command(int argc, char** argv);

}  // namespace pdsfem::cli

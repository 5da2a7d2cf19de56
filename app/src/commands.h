// The engine's commands of `pdsfem`. Each returns the process exit status: 0 success, 2 bad input,
// 1 other failures, 3 interrupted with state saved.
#pragma once

#include <cstdio>
#include <memory>

#include "pdsfem/ranks.h"
#include "pdsfem/status.h"

namespace pdsfem::cli {

// Prints "error[ at FIELD]: MESSAGE" on stderr and returns the status's exit code.
inline int report_error(const Status& s) {
  std::fprintf(stderr, "error%s%s: %s\n", s.field().empty() ? "" : " at ", s.field().c_str(), s.message().c_str());
  return s.exit_code();
}

int validate_command(int argc, char** argv);
int mesh_command(int argc, char** argv);
// With `ranks` (pdsfem-mpi), every rank runs this; rank 0 alone prints and writes files.
int run_command(int argc, char** argv, std::shared_ptr<Ranks> ranks = nullptr);
// SIGTERM and SIGINT (and, over ranks, SIGUSR1) ask the run for a checkpointed stop, also one that
// comes before the run has started. run_command installs them; pdsfem-mpi does it before MPI starts.
void install_stop_signals(bool over_ranks);
int render_command(int argc, char** argv);
int describe_command(int argc, char** argv);

}  // namespace pdsfem::cli

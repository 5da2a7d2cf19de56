// `pdsfem-mpi run ...`: `pdsfem run` with the scene split over the ranks of an MPI job
// (docs/parallel.md), e.g. `mpirun -np 4 build/bin/pdsfem-mpi run SCENE.json --out DIR`. A program
// of its own, so that `pdsfem` and the daemon never need an MPI runtime.
#include <mpi.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>

#include "commands.h"
#include "mpi_ranks.h"

int main(int argc, char** argv) {
  // A cancel that comes while MPI starts is kept, not a kill (SIGUSR1's default action).
  pdsfem::cli::install_stop_signals(true);
  // Each rank dies with the mpirun that started it (its parent: Open MPI gives every rank a process
  // group of its own, which a SIGKILL of mpirun's group does not reach). Open MPI 4.1 also aborts
  // ranks whose mpirun is gone (service.daemon_mpi's kill -9 case passes without this line); this
  // does not wait for it to notice.
  const pid_t launcher = ::getppid();
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != launcher) return 1;  // it died before the line above
  int provided = 0;
  // Funneled: OpenMP threads inside a rank; only the main thread talks.
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int status = 2;
  {
    auto ranks = std::make_shared<pdsfem::cli::MpiRanks>(MPI_COMM_WORLD);
    if (argc >= 2 && !std::strcmp(argv[1], "run")) {
      status = pdsfem::cli::run_command(argc - 1, argv + 1, ranks);
    } else if (ranks->rank() == 0) {
      std::fprintf(stderr,
                   "usage: mpirun -np N pdsfem-mpi run SCENE.json --out DIR [--threads N] [--progress bar|json|none]\n"
                   "       mpirun -np N pdsfem-mpi run --resume DIR [--threads N]\n");
    }
  }
  MPI_Finalize();
  return status;
}

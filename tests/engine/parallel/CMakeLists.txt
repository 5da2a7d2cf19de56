# The decomposition without MPI: each rank's sweep, lists and cuts, built for every rank in one
# process (a decomposition's set-up does not talk).
pdsfem_add_test(test_decomposition test_decomposition.cpp)

# pdsfem-mpi over 1-4 ranks against the threaded engine (built with -DPDSFEM_MPI=ON, as the
# README's test command builds it).
if(PDSFEM_MPI)
  add_test(NAME engine.mpi_runs
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_runs.py $<TARGET_FILE:pdsfem>
                   $<TARGET_FILE:pdsfem-mpi> ${PROJECT_SOURCE_DIR})
  # PROCESSORS 2: it runs 4 ranks on this 2-core machine, so under `ctest -j2` it runs alone and does
  # not starve the timing-sensitive daemon tests beside it.
  set_tests_properties(engine.mpi_runs PROPERTIES TIMEOUT 900 PROCESSORS 2)
endif()

# MpiRanks itself under mpirun: every collective's values, and no allocation of its own once its
# buffers reach their size (on 2 ranks, one peer; on 3, two). Open MPI's mpirun, as Debian's
# openmpi-bin gives it and test_mpi_runs.py assumes: --oversubscribe and the run-as-root variables
# are its own.
if(PDSFEM_MPI)
  add_executable(test_mpi_ranks test_mpi_ranks.cpp ${PROJECT_SOURCE_DIR}/app/src/mpi_ranks.cpp)
  target_include_directories(test_mpi_ranks PRIVATE ${PROJECT_SOURCE_DIR}/app/src)
  target_link_libraries(test_mpi_ranks PRIVATE pdsfem_engine MPI::MPI_CXX pdsfem_warnings pdsfem_fp)
  foreach(ranks 2 3)
    add_test(NAME engine.mpi_ranks_${ranks}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe --bind-to none
                     $<TARGET_FILE:test_mpi_ranks>)
    set_tests_properties(engine.mpi_ranks_${ranks} PROPERTIES TIMEOUT 120 PROCESSORS 2
                         ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  endforeach()
endif()

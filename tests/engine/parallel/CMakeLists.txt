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

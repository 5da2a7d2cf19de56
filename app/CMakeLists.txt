# The `pdsfem` command: the engine's commands (run, render, describe, validate, mesh) on the public engine
# API, and the daemon's and its clients' from the service. Neither library depends on this folder.
include(GNUInstallDirs)
add_executable(pdsfem
  src/main.cpp
  src/mesh_command.cpp
  src/progress_printer.cpp
  src/render_command.cpp
  src/describe_command.cpp
  src/run_command.cpp
  src/validate_command.cpp)
target_include_directories(pdsfem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(pdsfem PRIVATE pdsfem_engine pdsfem_service pdsfem_warnings pdsfem_fp)
install(TARGETS pdsfem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# `pdsfem-mpi run`: the run command over MPI ranks (-DPDSFEM_MPI=ON). The engine needs no MPI:
# this program gives it pdsfem::Ranks on MPI (src/mpi_ranks.cpp).
if(PDSFEM_MPI)
  add_executable(pdsfem-mpi
    src/mpi_main.cpp
    src/mpi_ranks.cpp
    src/progress_printer.cpp
    src/run_command.cpp)
  target_include_directories(pdsfem-mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(pdsfem-mpi PRIVATE pdsfem_engine MPI::MPI_CXX pdsfem_warnings pdsfem_fp)
  install(TARGETS pdsfem-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

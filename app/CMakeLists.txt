# The `pdsfem` command: the engine's commands (run, render, validate, mesh) on the public engine
# API, and the daemon's and its clients' from the service. Neither library depends on this folder.
include(GNUInstallDirs)
add_executable(pdsfem
  src/main.cpp
  src/mesh_command.cpp
  src/progress_printer.cpp
  src/render_command.cpp
  src/run_command.cpp
  src/validate_command.cpp)
target_include_directories(pdsfem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(pdsfem PRIVATE pdsfem_engine pdsfem_service pdsfem_warnings pdsfem_fp)
install(TARGETS pdsfem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

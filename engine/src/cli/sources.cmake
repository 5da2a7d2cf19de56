# Engine commands of the pdsfem command line.
target_sources(pdsfem PRIVATE
  src/cli/validate_command.cpp
  src/cli/mesh_command.cpp
  src/cli/progress_printer.cpp
  src/cli/render_command.cpp
  src/cli/run_command.cpp)

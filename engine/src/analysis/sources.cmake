target_sources(pdsfem_engine PRIVATE
  src/analysis/hertz.cpp)
# Crack morphology, fragments and the crack surface files (io/crack_surface.cpp is the HDF5/XDMF
# writer of the analysis' surface; HDF5 stays inside io/).
target_sources(pdsfem_engine PRIVATE
  src/analysis/crack_facets.cpp
  src/analysis/describe_run.cpp
  src/analysis/fragments.cpp
  src/analysis/morphology.cpp
  src/analysis/resolution_guard.cpp
  src/analysis/run_artifacts.cpp
  src/io/crack_surface.cpp)

# The picture renderer: found in the source tree from a build tree, in share/pdsfem when installed.
include(GNUInstallDirs)
target_compile_definitions(pdsfem_engine PRIVATE
  PDSFEM_RENDER_SCRIPT_BUILD="${CMAKE_CURRENT_SOURCE_DIR}/scripts/render_run.py"
  PDSFEM_RENDER_SCRIPT_INSTALL="${CMAKE_INSTALL_FULL_DATADIR}/pdsfem/render_run.py")
install(PROGRAMS scripts/render_run.py DESTINATION ${CMAKE_INSTALL_DATADIR}/pdsfem)

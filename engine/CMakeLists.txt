# The engine library `pdsfem::engine`: public headers in include/pdsfem, one folder a layer in src/.
# Each layer's folder lists its own sources (sources.cmake), so layers can change independently.
add_library(pdsfem_engine SHARED)
add_library(pdsfem::engine ALIAS pdsfem_engine)
set_target_properties(pdsfem_engine PROPERTIES OUTPUT_NAME pdsfem EXPORT_NAME engine)
target_include_directories(pdsfem_engine
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(pdsfem_engine
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE pdsfem_warnings pdsfem_fp Eigen3::Eigen OpenMP::OpenMP_CXX)
target_link_libraries(pdsfem_engine PRIVATE CGAL::CGAL)  # used only by src/mesh/delaunay.cpp and isotropic_mesh.cpp
target_link_libraries(pdsfem_engine PRIVATE HDF5::HDF5)  # used only by src/io/
target_compile_definitions(pdsfem_engine PRIVATE PDSFEM_VERSION="${PROJECT_VERSION}")

target_sources(pdsfem_engine PRIVATE src/version.cpp src/run_folder.cpp)
foreach(layer io mesh model physics integrate parallel simulation analysis)
  include(src/${layer}/sources.cmake)
endforeach()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS pdsfem_engine EXPORT pdsfemTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/pdsfem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT pdsfemTargets NAMESPACE pdsfem:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pdsfem)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/pdsfemConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/pdsfemConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pdsfem)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pdsfemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pdsfemConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/pdsfemConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pdsfem)

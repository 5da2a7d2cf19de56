# Tests mirror the source tree. Each folder adds its own gtest sources to one binary per layer.
find_package(GTest REQUIRED)
include(GoogleTest)

# pdsfem_add_test(NAME sources...): a gtest binary registered with ctest, test by test.
function(pdsfem_add_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/engine/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE pdsfem_engine GTest::gtest_main pdsfem_warnings pdsfem_fp
                        Eigen3::Eigen OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE PDSFEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             PDSFEM_BINARY="$<TARGET_FILE:pdsfem>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(engine)
add_subdirectory(service)
add_subdirectory(slurm)
add_subdirectory(web)
add_subdirectory(bench)

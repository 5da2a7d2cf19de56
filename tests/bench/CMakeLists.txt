# Benchmarks: built with the tests, never run by ctest.
add_executable(bench_mesh bench_mesh.cpp)
target_include_directories(bench_mesh PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_mesh PRIVATE pdsfem_engine pdsfem_warnings pdsfem_fp)

add_executable(bench_fracture bench_fracture.cpp)
target_link_libraries(bench_fracture PRIVATE pdsfem_engine pdsfem_warnings pdsfem_fp)

add_executable(bench_step bench_step.cpp)
target_include_directories(bench_step PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
target_link_libraries(bench_step PRIVATE pdsfem_engine pdsfem_warnings pdsfem_fp OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)

add_executable(bench_checkpoint bench_checkpoint.cpp)
target_include_directories(bench_checkpoint PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
target_link_libraries(bench_checkpoint PRIVATE pdsfem_engine pdsfem_warnings pdsfem_fp nlohmann_json::nlohmann_json)

add_executable(bench_stability bench_stability.cpp)
target_include_directories(bench_stability PRIVATE ${PROJECT_SOURCE_DIR}/engine/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_stability PRIVATE pdsfem_engine pdsfem_warnings pdsfem_fp OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)

add_executable(probe_nucleation probe_nucleation.cpp)
target_include_directories(probe_nucleation PRIVATE ${PROJECT_SOURCE_DIR}/engine/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(probe_nucleation PRIVATE pdsfem_engine pdsfem_warnings pdsfem_fp OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json Eigen3::Eigen)

add_executable(bench_decomposition bench_decomposition.cpp)
target_include_directories(bench_decomposition PRIVATE ${PROJECT_SOURCE_DIR}/engine/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_decomposition PRIVATE pdsfem_engine pdsfem_warnings pdsfem_fp OpenMP::OpenMP_CXX)

add_executable(probe_patch_bound probe_patch_bound.cpp)
target_include_directories(probe_patch_bound PRIVATE ${PROJECT_SOURCE_DIR}/engine/src ${PROJECT_SOURCE_DIR}/tests/bench)
target_link_libraries(probe_patch_bound PRIVATE pdsfem_engine pdsfem_warnings pdsfem_fp OpenMP::OpenMP_CXX Eigen3::Eigen)

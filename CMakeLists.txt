# PDS-FEM for impact fracture of glass: the engine library (engine/), the job daemon and its clients
# (service/), the `pdsfem` command over both (app/), the tests and the benchmarks.
cmake_minimum_required(VERSION 3.25)
project(pdsfem VERSION 0.11.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(PDSFEM_WERROR "Treat warnings as errors" OFF)
option(PDSFEM_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(PDSFEM_BUILD_TESTS "Build the tests and benchmarks" ON)
option(PDSFEM_MPI "Also build pdsfem-mpi, the run command over MPI ranks (docs/parallel.md)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Warnings and floating-point rules live in one INTERFACE target that every target links.
add_library(pdsfem_warnings INTERFACE)
target_compile_options(pdsfem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter
                       $<$<BOOL:${PDSFEM_WERROR}>:-Werror>)
add_library(pdsfem_fp INTERFACE)
# Determinism: no contraction into FMA, no fast-math; same bits for any thread count.
target_compile_options(pdsfem_fp INTERFACE -ffp-contract=off -fno-fast-math)
if(PDSFEM_SANITIZE)
  target_compile_options(pdsfem_fp INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(pdsfem_fp INTERFACE -fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
if(PDSFEM_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

add_subdirectory(engine)
add_subdirectory(service)
add_subdirectory(app)

if(PDSFEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

#!/bin/sh
# Builds tests/bench/bench_stability against the engine library of a build folder (default
# build-report) without touching tests/bench/CMakeLists.txt. The same target in CMake would be:
#   add_executable(bench_stability bench_stability.cpp)
#   target_include_directories(bench_stability PRIVATE ${PROJECT_SOURCE_DIR}/engine/src ${PROJECT_SOURCE_DIR}/tests)
#   target_link_libraries(bench_stability PRIVATE pdsfem_engine pdsfem_warnings pdsfem_fp OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)
set -e
cd "$(dirname "$0")/../.."
BUILD=${1:-build-report}
LIB=$(find "$BUILD" -name 'libpdsfem.so*' -type f | head -1)
[ -n "$LIB" ] || { echo "no libpdsfem.so in $BUILD: cmake --build $BUILD --target pdsfem first" >&2; exit 1; }
mkdir -p "$BUILD/bin"
g++ -std=c++20 -O2 -fopenmp -ffp-contract=off -fno-fast-math -DNDEBUG \
  -Iengine/include -Iengine/src -Itests -I/usr/include/eigen3 \
  tests/bench/bench_stability.cpp -o "$BUILD/bin/bench_stability" \
  -L"$(dirname "$LIB")" -lpdsfem -Wl,-rpath,"$(cd "$(dirname "$LIB")" && pwd)"
echo "$BUILD/bin/bench_stability"

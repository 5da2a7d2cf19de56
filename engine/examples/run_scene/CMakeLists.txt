# A user's project that runs a scene with the installed engine:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/pdsfem/is/installed && cmake --build build
cmake_minimum_required(VERSION 3.25)
project(run_scene LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(pdsfem 0.11 REQUIRED)
add_executable(run_scene main.cpp)
target_link_libraries(run_scene PRIVATE pdsfem::engine)

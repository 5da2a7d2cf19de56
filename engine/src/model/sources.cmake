target_sources(pdsfem_engine PRIVATE
  src/model/tet_gradient.cpp
  src/model/barycentric_dual.cpp
  src/model/block_schedule.cpp
  src/model/model_build.cpp)

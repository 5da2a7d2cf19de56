target_sources(pdsfem_engine PRIVATE
  src/mesh/sizing_function.cpp
  src/mesh/structured_box.cpp
  src/mesh/point_set.cpp
  src/mesh/delaunay.cpp
  src/mesh/isotropic_mesh.cpp
  src/mesh/renumber.cpp
  src/mesh/quality.cpp
  src/mesh/build_mesh.cpp)

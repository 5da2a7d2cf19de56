target_sources(pdsfem_engine PRIVATE
  src/mesh/sizing_function.cpp
  src/mesh/structured_box.cpp)

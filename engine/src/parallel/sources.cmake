target_sources(pdsfem_engine PRIVATE
  src/parallel/decomposition.cpp)

target_sources(pdsfem_engine PRIVATE
  src/parallel/decomposition.cpp
  src/parallel/distributed_sum.cpp)

target_sources(pdsfem_engine PRIVATE
  src/analysis/hertz.cpp)

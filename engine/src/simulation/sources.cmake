target_sources(pdsfem_engine PRIVATE
  src/simulation/simulation.cpp
  src/simulation/checkpointing.cpp
  src/simulation/result_document.cpp
  src/simulation/run_loop.cpp)

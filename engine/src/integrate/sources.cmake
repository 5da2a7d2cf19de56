target_sources(pdsfem_engine PRIVATE
  src/integrate/scheme.cpp
  src/integrate/mass_split_bound.cpp
  src/integrate/stable_dt.cpp
  src/integrate/stepper.cpp)

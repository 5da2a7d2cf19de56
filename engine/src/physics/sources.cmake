target_sources(pdsfem_engine PRIVATE
  src/physics/elastic_force.cpp
  src/physics/sphere_contact.cpp
  src/physics/griffith.cpp
  src/physics/fracture.cpp)

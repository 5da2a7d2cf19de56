target_sources(pdsfem_engine PRIVATE
  src/io/atomic_file.cpp
  src/io/json_reader.cpp
  src/io/scene_json.cpp)

target_sources(pdsfem_engine PRIVATE
  src/io/json_reader.cpp
  src/io/scene_json.cpp)

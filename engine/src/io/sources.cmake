target_sources(pdsfem_engine PRIVATE
  src/io/atomic_file.cpp
  src/io/checkpoint.cpp
  src/io/json_file.cpp
  src/io/json_reader.cpp
  src/io/mass_split_cache.cpp
  src/io/scene_json.cpp)
# zlib's crc32 checksums the checkpoint datasets and files (checkpoint_format.md).
find_package(ZLIB REQUIRED)
target_link_libraries(pdsfem_engine PRIVATE ZLIB::ZLIB)
# OpenSSL's SHA-256 names the mass-split cache's entries (mass_split_cache.h).
target_link_libraries(pdsfem_engine PRIVATE OpenSSL::Crypto)

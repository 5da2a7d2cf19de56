# The scene parser, its JSON Schema and `pdsfem validate` against the shared corpus in corpus/scene.
pdsfem_add_test(test_io test_scene_json.cpp)
# Checkpoints: round trip, truncation and flipped bytes, resume after SIGTERM/SIGKILL, a writer
# killed at each stage, a full disk (child processes of the real binary).
pdsfem_add_test(test_checkpoint test_checkpoint.cpp)
add_dependencies(test_checkpoint pdsfem)
# The mass-split cache: the same bits with a stored split, damaged entries refused and replaced.
pdsfem_add_test(test_mass_split_cache test_mass_split_cache.cpp)
find_package(ZLIB REQUIRED)
target_link_libraries(test_mass_split_cache PRIVATE ZLIB::ZLIB)  # to forge an entry with a valid CRC
# h5py (Debian's python3-h5py) reads a checkpoint and finds the datasets checkpoint_format.md lists.
add_test(NAME checkpoint_readable_by_h5py
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_checkpoint_h5py.py $<TARGET_FILE:pdsfem>)
set_tests_properties(checkpoint_readable_by_h5py PROPERTIES TIMEOUT 300)

# The schema's verdict equals `pdsfem validate`'s on every good/bad document; parser_only_bad
# documents are schema-valid but refused (cross-field rules).
add_test(NAME scene_schema_agrees_with_parser
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_scene_schema.py $<TARGET_FILE:pdsfem> ${PROJECT_SOURCE_DIR})
# `pdsfem validate` exits 2 with a pointer on every bad input (corpus and hostile files), 1 on a
# missing file, and never crashes.
add_test(NAME validate_cli_bad_input
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_validate_cli.py $<TARGET_FILE:pdsfem> ${PROJECT_SOURCE_DIR})
set_tests_properties(scene_schema_agrees_with_parser validate_cli_bad_input PROPERTIES TIMEOUT 600)

# Crack morphology, fragments and chip size on synthetic crack sets; the crack surface files read
# back by real readers (meshio, h5py) and the renderer's pictures and bad-input handling.
pdsfem_add_test(test_analysis test_morphology.cpp test_crack_surface.cpp)
target_include_directories(test_analysis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# A run folder of a synthetic crack set for the Python tests below.
add_executable(write_crack_fixture write_crack_fixture.cpp)
target_include_directories(write_crack_fixture PRIVATE ${PROJECT_SOURCE_DIR}/engine/src ${PROJECT_SOURCE_DIR}/tests
                           ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(write_crack_fixture PRIVATE pdsfem_engine pdsfem_warnings pdsfem_fp nlohmann_json::nlohmann_json)

# cracks.xdmf opens in meshio (Debian's python3-meshio) and cracks.h5 in h5py with the triangles,
# points and depths we wrote; the renderer draws every picture of the folder; and on a missing or
# corrupt run folder it exits non-zero with a one-line reason, never a bare traceback.
add_test(NAME crack_files_open_in_meshio_and_h5py_and_render
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_crack_files.py
                 $<TARGET_FILE:write_crack_fixture> ${PROJECT_SOURCE_DIR}/engine/scripts/render_run.py)
set_tests_properties(crack_files_open_in_meshio_and_h5py_and_render PROPERTIES TIMEOUT 600)

# The renderer's fast triangle artist (one Gouraud-triangle call for all faces) draws inside every face
# what matplotlib's PolyCollection and Poly3DCollection draw, in painter's order, and stays out of the
# tight bounding box.
add_test(NAME render_faces_match_matplotlibs_collections
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_render_faces.py
                 ${PROJECT_SOURCE_DIR}/engine/scripts/render_run.py)
set_tests_properties(render_faces_match_matplotlibs_collections PROPERTIES TIMEOUT 120)

# `pdsfem describe` gives a real cracking run's recorded morphology from its scene and cracks.h5
# alone, and refuses folders that are not a finished run's or whose scene is not the run's mesh's.
add_test(NAME describe_cli_redescribes_a_run_and_refuses_bad_folders
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_describe_cli.py $<TARGET_FILE:pdsfem>)
set_tests_properties(describe_cli_redescribes_a_run_and_refuses_bad_folders PROPERTIES TIMEOUT 600)

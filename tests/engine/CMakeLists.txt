foreach(layer io mesh model physics integrate parallel simulation analysis cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()

# The installed library builds and runs a user's project (find_package(pdsfem)).
add_test(NAME engine.install_and_build_example
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_build_example.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(engine.install_and_build_example PROPERTIES TIMEOUT 600)

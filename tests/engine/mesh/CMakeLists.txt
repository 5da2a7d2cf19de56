pdsfem_add_test(test_mesh
  test_build_mesh.cpp
  test_mesh_quality.cpp
  test_mesh_command.cpp
  test_isotropic_mesh.cpp)

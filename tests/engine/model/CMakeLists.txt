pdsfem_add_test(test_model test_model.cpp)

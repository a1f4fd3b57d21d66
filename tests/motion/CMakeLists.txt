fras_add_test(motion_test primitive_test.cpp)

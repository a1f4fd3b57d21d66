fras_add_test(core_test config_test.cpp context_test.cpp plan_test.cpp)

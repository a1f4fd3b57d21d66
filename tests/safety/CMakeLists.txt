fras_add_test(safety_test hazard_test.cpp monitor_test.cpp fault_injector_test.cpp)

fras_add_test(monitor_test monitor_test.cpp api_test.cpp server_test.cpp episode_control_test.cpp)
target_link_libraries(monitor_test PRIVATE PkgConfig::HTTPLIB)

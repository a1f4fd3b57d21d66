fras_add_test(console_test console_test.cpp api_test.cpp server_test.cpp episode_control_test.cpp)
target_link_libraries(console_test PRIVATE PkgConfig::HTTPLIB)

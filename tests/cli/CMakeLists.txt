# The fras executable as a user runs it: exit codes and error lines of DESIGN.md.
add_executable(cli_test cli_test.cpp)
target_link_libraries(cli_test PRIVATE fras_warnings GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE FRAS_CLI="$<TARGET_FILE:fras_app>"
                                            FRAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test fras_app)
gtest_discover_tests(cli_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES LABELS cli)

# The fras executable as a user runs it: exit codes and error lines of docs/architecture.md ("Command line").
add_executable(cli_test cli_test.cpp run_test.cpp bad_input_test.cpp console_cli_test.cpp anywhere_test.cpp
                        bounded_input_test.cpp docs_test.cpp explain_test.cpp)
target_link_libraries(cli_test PRIVATE fras_warnings GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(cli_test PRIVATE FRAS_CLI="$<TARGET_FILE:fras_app>"
                                            FRAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                            FRAS_TCMALLOC=${FRAS_HEAP_TCMALLOC})
add_dependencies(cli_test fras_app)
gtest_discover_tests(cli_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES LABELS cli)

if(FRAS_WITH_MPI)
  add_test(NAME CliCampaign.MpiTwoRanksSameEpisodesAsOneProcess
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_campaign_test.sh $<TARGET_FILE:fras_app> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/mpi-work)
  set_tests_properties(CliCampaign.MpiTwoRanksSameEpisodesAsOneProcess PROPERTIES LABELS cli TIMEOUT 900)
endif()

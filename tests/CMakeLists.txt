find_package(GTest REQUIRED)
include(GoogleTest)

# The test executables of the unit label, all that the asan preset builds (CMakePresets.json): the
# fras executable and cli_test are built and run by the Release pass only.
add_custom_target(fras_unit_tests)

# fras_add_test(NAME sources...): one test executable per module folder.
function(fras_add_test name)
  add_executable(${name} ${ARGN})
  add_dependencies(fras_unit_tests ${name})
  target_link_libraries(${name} PRIVATE fras::fras fras_allocator fras_warnings GTest::gtest_main GTest::gmock fmt::fmt
                                        nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE FRAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             FRAS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS unit)
endfunction()

foreach(module core sim robot awareness reasoner motion safety ros prediction framework experiments console cli browser install layering python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

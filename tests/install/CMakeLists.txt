# `cmake --install` then `find_package(fras)` from a separate consumer project, and the installed CLI
# run from another folder after the prefix was moved.
add_test(NAME Install.ConsumerProjectFindsFras
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer-work
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(Install.ConsumerProjectFindsFras PROPERTIES LABELS install TIMEOUT 300)

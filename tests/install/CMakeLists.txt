# `cmake --install` then `find_package(fras)` from a separate consumer project.
add_test(NAME Install.ConsumerProjectFindsFras
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/consumer-work)
set_tests_properties(Install.ConsumerProjectFindsFras PROPERTIES LABELS install TIMEOUT 300)

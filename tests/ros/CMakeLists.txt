# fras over ROS 1 with real ROS pieces (roscore, rostopic, fras psm), through pytest on Debian's
# python3 (the one with python3-genmsg). Only when the ros module is built; otherwise say why.
if(NOT FRAS_HAVE_ROS)
  add_test(NAME Ros.skipped COMMAND ${CMAKE_COMMAND} -E echo
                                    "ROS 1 not built (scripts/setup.sh installs it): the ROS tests are skipped")
  set_tests_properties(Ros.skipped PROPERTIES LABELS ros)
  return()
endif()
fras_add_test(ros_test conversions_test.cpp)
add_test(NAME Ros.live COMMAND ${FRAS_ROS_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_ros.py)
set_tests_properties(
  Ros.live
  PROPERTIES LABELS ros WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TIMEOUT 600 RUN_SERIAL ON
             ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;FRAS_CLI=$<TARGET_FILE:fras_app>;FRAS_SOURCE_DIR=${PROJECT_SOURCE_DIR};FRAS_BINARY_DIR=${PROJECT_BINARY_DIR}")

# The Python module through pytest (Debian python3-pytest), only when it is built. Each test
# file is one ctest entry; they import the package from the build tree (README).
if(NOT FRAS_WITH_PYTHON)
  return()
endif()
foreach(name run env agent install typing)
  add_test(NAME Python.${name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(
    Python.${name}
    PROPERTIES LABELS python WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TIMEOUT 120
               ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${FRAS_PYTHON_BUILD_DIR};FRAS_CLI=$<TARGET_FILE:fras_app>;FRAS_SOURCE_DIR=${PROJECT_SOURCE_DIR};FRAS_BINARY_DIR=${PROJECT_BINARY_DIR};FRAS_PYTHON_INSTALL_DIR=${FRAS_PYTHON_INSTALL_DIR}")
endforeach()

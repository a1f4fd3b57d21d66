# The Python module (python/): FRAS_WITH_PYTHON is on by default when Debian's pybind11 and
# Python 3's development files are found. Not with sanitizers: a sanitized extension module needs
# the sanitizer runtime preloaded into python3 (LD_PRELOAD), so the asan preset builds without it.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter, for which python3-numpy and pybind11-dev are built (not a pyenv shim).
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the fras module")
endif()
set(FRAS_PYTHON_DEFAULT OFF)
if(NOT FRAS_SANITIZE)
  find_package(Python3 COMPONENTS Interpreter Development QUIET)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(FRAS_PYTHON_DEFAULT ON)
  endif()
endif()
option(FRAS_WITH_PYTHON "Build the Python module fras (pybind11)" ${FRAS_PYTHON_DEFAULT})

if(FRAS_WITH_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  # Where `cmake --install` puts the package, relative to the prefix: the interpreter's own
  # site-packages layout (lib/python3.X/site-packages); PYTHONPATH=PREFIX/that imports it.
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
            "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '', 'base': ''}).lstrip('/'))"
    OUTPUT_VARIABLE FRAS_PYTHON_SITE OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  set(FRAS_PYTHON_INSTALL_DIR "${FRAS_PYTHON_SITE}" CACHE STRING "Install folder of the fras package, relative to the prefix")
  # The package in the build tree: PYTHONPATH=build/<preset>/python imports it.
  set(FRAS_PYTHON_BUILD_DIR "${PROJECT_BINARY_DIR}/python")
endif()

cmake_minimum_required(VERSION 3.25)
project(fras VERSION 0.1.0 DESCRIPTION "Framework for autonomous Robot-Assisted Surgery in deformable anatomy"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")

option(FRAS_BUILD_TESTS "Build the test suite" ON)
option(FRAS_BUILD_BENCH "Build the benchmarks" ON)
option(FRAS_WITH_MPI "Distribute campaigns with MPI" OFF)
option(FRAS_WERROR "Treat warnings as errors in project code" ON)
option(FRAS_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang++, the fuzz preset)" OFF)
option(FRAS_WITH_ROS "Build the ROS 1 transport (src/ros, `fras psm`, `--robot ros`) when Debian's ROS 1 is found" ON)
option(FRAS_WITH_TCMALLOC "Link the executables with tcmalloc instead of glibc malloc (faster planning)" ON)
set(FRAS_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

include(GNUInstallDirs)
# Installed executables find libfras relative to themselves.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
include(FrasDependencies)
include(FrasRos)
include(FrasPython)

# Every project target gets the same warnings; third-party headers are included as SYSTEM.
add_library(fras_warnings INTERFACE)
target_compile_options(fras_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                               $<$<BOOL:${FRAS_WERROR}>:-Werror>)
if(FRAS_SANITIZE)
  target_compile_options(fras_warnings INTERFACE -fsanitize=${FRAS_SANITIZE} -fno-omit-frame-pointer
                                                 -fno-sanitize-recover=all)
  target_link_options(fras_warnings INTERFACE -fsanitize=${FRAS_SANITIZE})
endif()

# One library target per module (cmake/FrasModule.cmake), each seeing only the headers of the
# modules below it; libfras (fras::fras, installed for consumers) is made of all of them.
include(FrasModule)
add_library(fras SHARED)
add_library(fras::fras ALIAS fras)
set_target_properties(fras PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                      EXPORT_NAME fras)
target_include_directories(fras PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                       $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fras>)
target_link_libraries(fras PUBLIC Eigen3::Eigen PRIVATE fras_warnings)

# Modules in their dependency order (docs/architecture.md, "Modules"); each src/<module>/CMakeLists.txt declares its target
# with fras_module(<module> DEPENDS ...). Folders not (yet) in the tree are skipped.
foreach(module core sim robot awareness reasoner motion safety ros prediction framework experiments console)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
  endif()
endforeach()
get_property(fras_modules GLOBAL PROPERTY FRAS_MODULES)
foreach(module IN LISTS fras_modules)
  target_link_libraries(fras PRIVATE fras_${module})
endforeach()
add_subdirectory(apps/fras)
if(FRAS_WITH_PYTHON)
  add_subdirectory(python)
endif()

if(FRAS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FRAS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(FRAS_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

include(FrasInstall)

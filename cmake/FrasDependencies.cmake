# Finds every third-party dependency; all come from Debian packages (scripts/setup.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(pugixml REQUIRED)
find_package(ZLIB REQUIRED)
# cpp-httplib (Debian's libcpp-httplib-dev: a shared library and its pkg-config file), for the console.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# CHOLMOD (SuiteSparse 5.x in bookworm ships no CMake config).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(fras_cholmod INTERFACE)
target_include_directories(fras_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(fras_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY})

# clingo: Debian's gringo ships libclingo.so.3.0 without headers; scripts/setup.sh puts the
# headers of the same version into build-deps/clingo.
set(FRAS_CLINGO_INCLUDE_DIR "${PROJECT_SOURCE_DIR}/build-deps/clingo" CACHE PATH "Folder with clingo.h and clingo.hh")
if(NOT EXISTS "${FRAS_CLINGO_INCLUDE_DIR}/clingo.hh")
  message(FATAL_ERROR "clingo.hh not found in ${FRAS_CLINGO_INCLUDE_DIR}: run scripts/setup.sh first")
endif()
find_library(CLINGO_LIBRARY NAMES clingo libclingo.so.3.0 libclingo.so.3 PATHS /usr/lib /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} REQUIRED)
add_library(fras_clingo INTERFACE)
target_include_directories(fras_clingo SYSTEM INTERFACE ${FRAS_CLINGO_INCLUDE_DIR})
target_link_libraries(fras_clingo INTERFACE ${CLINGO_LIBRARY})

# tcmalloc (gperftools' tcmalloc_minimal) as the heap of fras's executables, tests and benchmarks
# (fras_allocator): glibc's malloc and free were 28% of a plan's instructions in clingo's grounder
# (BENCHMARKS.md). Linked with --no-as-needed, since nothing calls it by name. Not with sanitizers,
# which bring their own allocator.
add_library(fras_allocator INTERFACE)
set(FRAS_HEAP_TCMALLOC 0)
if(FRAS_WITH_TCMALLOC AND NOT FRAS_SANITIZE)
  set(FRAS_HEAP_TCMALLOC 1)
  find_library(TCMALLOC_LIBRARY NAMES tcmalloc_minimal REQUIRED)
  target_link_libraries(fras_allocator INTERFACE "-Wl,--push-state,--no-as-needed" ${TCMALLOC_LIBRARY}
                                                 "-Wl,--pop-state")
endif()

if(FRAS_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

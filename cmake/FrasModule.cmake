# fras_module(<name> [DEPENDS <module>...]): the library target fras_<name> of src/<name>/, an
# OBJECT library (libfras is made of all of them, FRAS_MODULES in the order they were added).
#
# The layering of docs/architecture.md ("Modules") is enforced by what a module's code can see: the
# include path of fras_<name> holds only build/layers/<m>/ for <name> itself and for the modules it
# DEPENDS on (transitively, through PUBLIC linking), and each such folder holds a single link
# <m> -> src/<m>. So `#include "reasoner/reasoner.hpp"` in src/sim fails to compile ("No such file
# or directory"); tests/layering checks this for every pair of modules. The tests, benchmarks and
# apps link fras::fras, whose include path is all of src/.
function(fras_module name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "DEPENDS")
  set(target fras_${name})
  add_library(${target} OBJECT)
  set(layer "${PROJECT_BINARY_DIR}/layers/${name}")
  file(MAKE_DIRECTORY "${layer}")
  file(CREATE_LINK "${PROJECT_SOURCE_DIR}/src/${name}" "${layer}/${name}" SYMBOLIC)
  target_include_directories(${target} PUBLIC "${layer}")
  foreach(dep IN LISTS arg_DEPENDS)
    if(NOT TARGET fras_${dep})
      message(FATAL_ERROR "module ${name}: depends on ${dep}, which is not a module added before it")
    endif()
    target_link_libraries(${target} PUBLIC fras_${dep})
  endforeach()
  target_link_libraries(${target} PRIVATE fras_warnings)
  set_property(TARGET ${target} PROPERTY FRAS_DEPENDS "${arg_DEPENDS}")
  set_property(GLOBAL APPEND PROPERTY FRAS_MODULES ${name})
endfunction()

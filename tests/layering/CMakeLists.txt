# The layering of docs/architecture.md ("Modules"), checked on the module targets' real include paths
# (cmake/FrasModule.cmake): each module sees exactly itself and the modules it depends on, never a
# module added after it, and an upward include fails to compile. Writes one line per module:
# <module>|<modules it should see>|<its include directories>.
get_property(modules GLOBAL PROPERTY FRAS_MODULES)
set(lines "")
foreach(module IN LISTS modules)
  # Transitive closure of the declared DEPENDS.
  set(closure ${module})
  set(queue ${module})
  while(queue)
    list(POP_FRONT queue current)
    get_target_property(deps fras_${current} FRAS_DEPENDS)
    foreach(dep IN LISTS deps)
      if(NOT dep IN_LIST closure)
        list(APPEND closure ${dep})
        list(APPEND queue ${dep})
      endif()
    endforeach()
  endwhile()
  list(JOIN closure " " closure)
  string(APPEND lines "${module}|${closure}|$<JOIN:$<TARGET_PROPERTY:fras_${module},INCLUDE_DIRECTORIES>, >\n")
endforeach()
list(JOIN modules " " modules)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/modules.txt CONTENT "${lines}")
add_test(NAME Layering.UpwardIncludesFailToCompile
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.sh ${CMAKE_CXX_COMPILER}
                 ${CMAKE_CURRENT_BINARY_DIR}/modules.txt ${PROJECT_SOURCE_DIR} "${modules}"
                 ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(Layering.UpwardIncludesFailToCompile PROPERTIES LABELS unit TIMEOUT 60)

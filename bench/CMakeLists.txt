# Benchmarks (Google Benchmark), one folder per module; results go in BENCHMARKS.md.
find_package(benchmark REQUIRED)

# fras_add_bench(NAME sources...)
function(fras_add_bench name)
  add_executable(${name} ${ARGN} ${PROJECT_SOURCE_DIR}/bench/bench_main.cpp)
  target_link_libraries(${name} PRIVATE fras::fras fras_allocator fras_warnings benchmark::benchmark fmt::fmt)
  target_compile_definitions(${name} PRIVATE FRAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

foreach(module sim reasoner prediction framework ros)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

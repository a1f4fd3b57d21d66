fras_add_bench(sim_bench sim_bench.cpp)

# Tick by tick, for callgrind (see the file's header).
add_executable(sim_ticks sim_ticks.cpp)
target_link_libraries(sim_ticks PRIVATE fras::fras fras_allocator fras_warnings fmt::fmt)

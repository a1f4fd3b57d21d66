# lookahead_bench: the wall time of one look-ahead candidate and of one predictive decision (the
# reasoner's ranking, the candidates' simulation, the plan), BENCHMARKS.md.
add_executable(lookahead_bench lookahead_bench.cpp)
target_link_libraries(lookahead_bench PRIVATE fras::fras fras_allocator fras_warnings fmt::fmt)
target_compile_definitions(lookahead_bench PRIVATE FRAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# lookahead_mesh_bench: a coarser look-ahead mesh's predictions against the episode mesh's, candidate
# by candidate (BENCHMARKS.md, "prediction").
add_executable(lookahead_mesh_bench lookahead_mesh_bench.cpp)
target_link_libraries(lookahead_mesh_bench PRIVATE fras::fras fras_allocator fras_warnings fmt::fmt)

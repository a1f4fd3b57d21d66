# Module awareness: Alg. 1–2 (fluents from observations, failure check, motion targets).
target_sources(fras PRIVATE block_grid.cpp situation_awareness.cpp)
target_link_libraries(fras PRIVATE fmt::fmt)

# Module awareness: Alg. 1–2 (fluents from observations, failure check, motion targets).
fras_module(awareness DEPENDS core)
target_sources(fras_awareness PRIVATE block_grid.cpp situation_awareness.cpp)
target_link_libraries(fras_awareness PRIVATE fmt::fmt)

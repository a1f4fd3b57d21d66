target_sources(fras PRIVATE types.cpp config.cpp context.cpp plan.cpp allocator.cpp)
target_link_libraries(fras PRIVATE yaml-cpp fmt::fmt)

# Module core: plain data types, units, errors, config structs and the YAML loader, seeded RNG.
fras_module(core)
target_sources(fras_core PRIVATE types.cpp config.cpp context.cpp plan.cpp allocator.cpp)
target_link_libraries(fras_core PUBLIC Eigen3::Eigen PRIVATE yaml-cpp fmt::fmt)

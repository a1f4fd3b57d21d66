# Module core: plain data types, units, errors, config structs and the YAML loader, seeded RNG.
fras_module(core)
target_sources(fras_core PRIVATE types.cpp config.cpp context.cpp plan.cpp allocator.cpp data_dir.cpp)
target_link_libraries(fras_core PUBLIC Eigen3::Eigen PRIVATE yaml-cpp fmt::fmt ${CMAKE_DL_LIBS})
# data_dir.cpp: the shipped data (asp/, configs/, web/) next to the installed library, in the source
# tree, or at the configured prefix.
target_compile_definitions(fras_core PRIVATE FRAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             FRAS_DATADIR_REL="${CMAKE_INSTALL_DATADIR}"
                                             FRAS_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}")

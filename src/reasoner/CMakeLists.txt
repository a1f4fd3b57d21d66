# Module reasoner: the clingo driver; the knowledge base lives in asp/.
fras_module(reasoner DEPENDS core)
target_sources(fras_reasoner PRIVATE reasoner.cpp explanation.cpp)
target_link_libraries(fras_reasoner PRIVATE fras_clingo fmt::fmt Threads::Threads)
target_compile_definitions(fras_reasoner PRIVATE FRAS_ASP_BUILD_DIR="${PROJECT_SOURCE_DIR}/asp"
                                                 FRAS_ASP_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/fras/asp")

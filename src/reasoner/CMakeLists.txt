# Module reasoner: the clingo driver; the knowledge base lives in asp/.
fras_module(reasoner DEPENDS core)
# reasoner.cpp drives clingo (grounding schedule, horizons, deadline); program.cpp loads the
# knowledge base and the observation's rules, context_facts.cpp reads exported context files,
# model.cpp reads the plan from a model, explanation.cpp says why in words.
target_sources(fras_reasoner PRIVATE reasoner.cpp program.cpp context_facts.cpp model.cpp explanation.cpp)
target_link_libraries(fras_reasoner PRIVATE fras_clingo fmt::fmt Threads::Threads)
target_compile_definitions(fras_reasoner PRIVATE FRAS_ASP_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/fras/asp")

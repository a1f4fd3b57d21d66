# Module reasoner: the clingo driver; the knowledge base lives in asp/.
target_sources(fras PRIVATE reasoner.cpp explanation.cpp)
target_link_libraries(fras PRIVATE fras_clingo fmt::fmt Threads::Threads)

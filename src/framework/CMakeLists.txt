target_sources(fras PRIVATE scenario.cpp)

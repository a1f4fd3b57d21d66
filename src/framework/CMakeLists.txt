target_sources(fras PRIVATE scenario.cpp episode.cpp trace.cpp world.cpp fras_loop.cpp)
target_link_libraries(fras PRIVATE nlohmann_json::nlohmann_json)

target_sources(fras PRIVATE scenario.cpp episode.cpp)
target_link_libraries(fras PRIVATE nlohmann_json::nlohmann_json)

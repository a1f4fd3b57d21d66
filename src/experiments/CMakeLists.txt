target_sources(fras PRIVATE campaign.cpp plan_bench.cpp)
target_link_libraries(fras PRIVATE nlohmann_json::nlohmann_json)

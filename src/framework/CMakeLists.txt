# Module framework: the episode loop (Fig. 2), scenario generation, the world, the safety bridge,
# the trace and record.
fras_module(framework DEPENDS core sim robot awareness reasoner motion safety prediction)
target_sources(fras_framework PRIVATE scenario.cpp episode_result.cpp trace.cpp record.cpp world.cpp episode.cpp predictive.cpp step.cpp
                                      safety_bridge.cpp)
target_link_libraries(fras_framework PRIVATE nlohmann_json::nlohmann_json)

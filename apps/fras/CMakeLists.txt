add_executable(fras_app main.cpp common_options.cpp cmd_config.cpp cmd_sim.cpp cmd_plan.cpp cmd_plan_bench.cpp cmd_run.cpp
                        cmd_campaign.cpp cmd_monitor.cpp cmd_psm.cpp cmd_oracle.cpp)
set_target_properties(fras_app PROPERTIES OUTPUT_NAME fras)
target_link_libraries(fras_app PRIVATE fras::fras fras_allocator fras_warnings CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(fras_app PRIVATE FRAS_VERSION="${PROJECT_VERSION}")
if(FRAS_HAVE_ROS)
  target_compile_definitions(fras_app PRIVATE FRAS_HAVE_ROS=1)
endif()

# Module experiments: campaigns, the planning benchmark (plan_bench), statistics, reports.
target_sources(fras PRIVATE campaign.cpp distributed.cpp plan_bench.cpp)
target_link_libraries(fras PRIVATE nlohmann_json::nlohmann_json)
if(FRAS_WITH_MPI)
  target_link_libraries(fras PRIVATE MPI::MPI_CXX)
  target_compile_definitions(fras PRIVATE FRAS_WITH_MPI)
endif()

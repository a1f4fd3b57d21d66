# Module experiments: campaigns, the planning benchmark (plan_bench), statistics, reports.
fras_module(experiments DEPENDS framework)
target_sources(fras_experiments PRIVATE campaign.cpp distributed.cpp oracle.cpp plan_bench.cpp statistics.cpp)
target_link_libraries(fras_experiments PRIVATE nlohmann_json::nlohmann_json TBB::tbb)
if(FRAS_WITH_MPI)
  target_link_libraries(fras_experiments PRIVATE MPI::MPI_CXX)
  target_compile_definitions(fras_experiments PRIVATE FRAS_WITH_MPI)
endif()

# libFuzzer targets, built by the fuzz preset: clang++ with -fsanitize=fuzzer-no-link,address
# on the parsers and -fsanitize=fuzzer on the targets. Only the parsers' sources are compiled (the
# config loader, the mesh readers, the context reader, the episode JSON reader, the console's
# request handling, the record reader and its replay), not the solver, so that the build stays
# small enough for scripts/test.sh; scripts/fuzz.sh runs the targets.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "FRAS_BUILD_FUZZ needs clang++ (libFuzzer): use the fuzz preset")
endif()

set(src ${PROJECT_SOURCE_DIR}/src)
add_library(fras_fuzz_parsers STATIC
            ${src}/core/config.cpp ${src}/core/types.cpp ${src}/core/context.cpp ${src}/core/plan.cpp
            ${src}/core/data_dir.cpp
            ${src}/sim/mesh/mesh.cpp ${src}/sim/mesh/mesh_io.cpp ${src}/sim/mesh/msh_reader.cpp
            ${src}/sim/mesh/vtk_legacy_reader.cpp ${src}/sim/mesh/vtu_reader.cpp ${src}/sim/mesh/mesh_writers.cpp
            ${src}/reasoner/reasoner.cpp ${src}/reasoner/program.cpp ${src}/reasoner/context_facts.cpp
            ${src}/reasoner/model.cpp ${src}/reasoner/explanation.cpp
            ${src}/framework/scenario.cpp ${src}/framework/episode_result.cpp)
target_include_directories(fras_fuzz_parsers PUBLIC ${src})
target_link_libraries(fras_fuzz_parsers PUBLIC Eigen3::Eigen yaml-cpp fmt::fmt nlohmann_json::nlohmann_json
                                               fras_clingo pugixml::pugixml ZLIB::ZLIB Threads::Threads
                                        PRIVATE fras_warnings)
target_compile_definitions(fras_fuzz_parsers PRIVATE FRAS_ASP_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/fras/asp"
                                                     FRAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                     FRAS_DATADIR_REL="${CMAKE_INSTALL_DATADIR}"
                                                     FRAS_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}")

add_custom_target(fuzz_targets)
function(fras_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE fras_fuzz_parsers fras_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_targets ${name})
endfunction()

fras_add_fuzzer(fuzz_config fuzz_config.cpp)
fras_add_fuzzer(fuzz_context fuzz_context.cpp)
fras_add_fuzzer(fuzz_episode_json fuzz_episode_json.cpp)
foreach(format msh vtk vtu)
  fras_add_fuzzer(fuzz_mesh_${format} fuzz_mesh.cpp)
  target_compile_definitions(fuzz_mesh_${format} PRIVATE FRAS_FUZZ_MESH_EXT=".${format}")
endforeach()

# The console's request handling (console/api.cpp) with the Console and the record lines it
# keeps; the FE simulation it never reaches is stubbed (console_tissue_stub.cpp).
add_library(fras_fuzz_console STATIC ${src}/console/api.cpp ${src}/console/console.cpp
                                     ${src}/framework/record.cpp
                                     console_tissue_stub.cpp)
target_link_libraries(fras_fuzz_console PUBLIC fras_fuzz_parsers PRIVATE fras_warnings)
target_compile_definitions(fras_fuzz_console PRIVATE FRAS_WEB_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/fras/web")
fras_add_fuzzer(fuzz_console fuzz_console.cpp)
target_link_libraries(fuzz_console PRIVATE fras_fuzz_console)

# The record reader (framework/record.cpp) and the console's replay of a record (console/console.cpp).
fras_add_fuzzer(fuzz_record fuzz_record.cpp)
target_link_libraries(fuzz_record PRIVATE fras_fuzz_console)

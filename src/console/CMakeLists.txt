# Module console: the supervisor's console server (HTTP, live stream, controls, replay); the page
# it serves is in web/.
fras_module(console DEPENDS framework)
target_sources(fras_console PRIVATE console.cpp api.cpp server.cpp)
target_link_libraries(fras_console PRIVATE PkgConfig::HTTPLIB Threads::Threads fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(fras_console PRIVATE FRAS_WEB_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/fras/web")

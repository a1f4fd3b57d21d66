# Module monitor: the supervisor's console server (HTTP, live stream, controls, replay); the page
# it serves is in web/.
fras_module(monitor DEPENDS framework)
target_sources(fras_monitor PRIVATE monitor.cpp api.cpp server.cpp)
target_link_libraries(fras_monitor PRIVATE PkgConfig::HTTPLIB Threads::Threads fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(fras_monitor PRIVATE FRAS_WEB_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/fras/web")

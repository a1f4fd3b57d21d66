# Installs the library, its headers, the asp/ knowledge base and a CMake package config,
# so that another project can `find_package(fras)` and link `fras::fras`.
include(CMakePackageConfigHelpers)

install(TARGETS fras EXPORT frasTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS fras_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fras
        FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/asp/ DESTINATION ${CMAKE_INSTALL_DATADIR}/fras/asp
        FILES_MATCHING PATTERN "*.lp")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/fras/configs)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/fras/web
        FILES_MATCHING PATTERN "*.html" PATTERN "*.js" PATTERN "*.css")
install(EXPORT frasTargets NAMESPACE fras:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fras)
set(FRAS_ASP_INSTALL_REL ${CMAKE_INSTALL_DATADIR}/fras/asp)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/frasConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/frasConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fras
                              PATH_VARS FRAS_ASP_INSTALL_REL)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/frasConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/frasConfig.cmake ${PROJECT_BINARY_DIR}/frasConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fras)

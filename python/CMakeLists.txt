# The `fras` Python package: the pybind11 extension fras._fras and fras/__init__.py, laid out in
# ${FRAS_PYTHON_BUILD_DIR}/fras so that the build tree is importable (README).
pybind11_add_module(fras_python MODULE NO_EXTRAS module.cpp convert.cpp retraction_env.cpp observation.cpp)
set_target_properties(fras_python PROPERTIES OUTPUT_NAME _fras LIBRARY_OUTPUT_DIRECTORY ${FRAS_PYTHON_BUILD_DIR}/fras)
target_link_libraries(fras_python PRIVATE fras::fras fras_warnings fmt::fmt)
target_compile_definitions(fras_python PRIVATE FRAS_VERSION="${PROJECT_VERSION}")
# The Python files, the extension's type stub (_fras.pyi) and the PEP 561 marker (py.typed).
set(FRAS_PYTHON_FILES fras/__init__.py fras/spaces.py fras/_fras.pyi fras/py.typed)
foreach(file ${FRAS_PYTHON_FILES})
  configure_file(${file} ${FRAS_PYTHON_BUILD_DIR}/${file} COPYONLY)
endforeach()

# Installed into PREFIX/${FRAS_PYTHON_INSTALL_DIR}/fras; the module finds libfras in PREFIX/lib.
file(RELATIVE_PATH FRAS_PYTHON_TO_LIB "/${FRAS_PYTHON_INSTALL_DIR}/fras" "/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(fras_python PROPERTIES INSTALL_RPATH "$ORIGIN/${FRAS_PYTHON_TO_LIB}")
install(TARGETS fras_python LIBRARY DESTINATION ${FRAS_PYTHON_INSTALL_DIR}/fras)
install(FILES ${FRAS_PYTHON_FILES} DESTINATION ${FRAS_PYTHON_INSTALL_DIR}/fras)

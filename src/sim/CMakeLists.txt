# Module sim: FE tissue simulation (DESIGN.md §Simulation, issue 3).
fras_module(sim DEPENDS core)
target_sources(fras_sim PRIVATE mesh.cpp mesh_io.cpp vtu_reader.cpp material.cpp sparse_cholesky.cpp simulation.cpp vtk_series.cpp)
# CHOLMOD's supernodal factorisation calls BLAS; link OpenBLAS explicitly (ahead of CHOLMOD) so
# that Debian's reference BLAS is never picked, whatever the alternatives system points to.
find_library(FRAS_OPENBLAS_LIBRARY NAMES openblas REQUIRED)
target_link_libraries(fras_sim PRIVATE ${FRAS_OPENBLAS_LIBRARY} fras_cholmod TBB::tbb fmt::fmt
                                       pugixml::pugixml yaml-cpp ZLIB::ZLIB)

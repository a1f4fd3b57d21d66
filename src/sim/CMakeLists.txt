# Module sim: FE tissue simulation (docs/architecture.md, "Simulation").
fras_module(sim DEPENDS core)
# One folder per unit: mesh/ (tetrahedral meshes; MSH, legacy VTK and VTU read and written),
# material/ (hyperelastic laws, one file per law), contact/ (the support barrier), linalg/ (the node-block Newton
# matrix, PCG, sparse Cholesky on CHOLMOD, the NewtonProblem interface), assembly/ (the incremental
# potential, a NewtonProblem), solver/ (Newton on any NewtonProblem); the folders include only
# folders listed before them, never simulation*. simulation.cpp is the tissue they simulate,
# simulation_tick.cpp its tick (load continuation, dynamic relaxation), simulation_probes.cpp what
# benches and tests read inside it; vtk_series.cpp writes its state as a ParaView time series.
target_sources(fras_sim PRIVATE mesh/mesh.cpp mesh/mesh_io.cpp mesh/msh_reader.cpp mesh/vtk_legacy_reader.cpp
                                mesh/vtu_reader.cpp mesh/mesh_writers.cpp vtk_series.cpp
                                material/material.cpp material/st_venant_kirchhoff.cpp
                                material/stable_neo_hookean.cpp material/corotated_linear.cpp
                                linalg/sparse_cholesky.cpp linalg/approximate_solve.cpp linalg/node_block_matrix.cpp
                                assembly/element_assembly.cpp assembly/incremental_potential.cpp
                                solver/newton.cpp simulation.cpp simulation_tick.cpp
                                simulation_probes.cpp)
# CHOLMOD's supernodal factorisation calls BLAS; link OpenBLAS explicitly (ahead of CHOLMOD) so
# that Debian's reference BLAS is never picked, whatever the alternatives system points to.
find_library(FRAS_OPENBLAS_LIBRARY NAMES openblas REQUIRED)
target_link_libraries(fras_sim PRIVATE ${FRAS_OPENBLAS_LIBRARY} fras_cholmod TBB::tbb fmt::fmt
                                       pugixml::pugixml yaml-cpp ZLIB::ZLIB)
# Compiled on their own in unity builds, so that scripts/tidy.sh can check every other unity
# file with clang 14, which cannot compile these two (their target_clones on templates).
set_source_files_properties(linalg/sparse_cholesky.cpp linalg/approximate_solve.cpp
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

fras_add_test(sim_test material_test.cpp mesh_test.cpp simulation_test.cpp sparse_cholesky_test.cpp springs_test.cpp
              robustness_test.cpp vtu_test.cpp potential_test.cpp)
# vtu_test writes the encodings VTK writes: base64 (yaml-cpp) and zlib.
target_link_libraries(sim_test PRIVATE yaml-cpp ZLIB::ZLIB)

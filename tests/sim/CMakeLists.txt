fras_add_test(sim_test material_test.cpp mesh_test.cpp simulation_test.cpp sparse_cholesky_test.cpp springs_test.cpp
              robustness_test.cpp)

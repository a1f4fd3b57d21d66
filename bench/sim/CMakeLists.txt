fras_add_bench(sim_bench sim_bench.cpp)

fras_add_bench(safety_bench safety_bench.cpp)

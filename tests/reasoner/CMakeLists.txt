fras_add_test(reasoner_test reasoner_test.cpp fixtures_test.cpp agreement_test.cpp plan_bench_test.cpp
              context_reader_test.cpp)

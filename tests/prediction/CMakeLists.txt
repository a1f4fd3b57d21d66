fras_add_test(prediction_test candidate_test.cpp oracle_test.cpp)

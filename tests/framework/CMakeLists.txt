fras_add_test(framework_test scenario_test.cpp episode_result_test.cpp episode_test.cpp paper_profile_test.cpp
              record_test.cpp safety_loop_test.cpp predictive_test.cpp step_test.cpp)

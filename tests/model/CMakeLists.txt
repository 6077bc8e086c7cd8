add_executable(frameplan_model_tests
  fit_test.cpp
  models_file_test.cpp)
target_link_libraries(frameplan_model_tests PRIVATE
  frameplan_model GTest::gtest_main frameplan_options)
gtest_discover_tests(frameplan_model_tests DISCOVERY_TIMEOUT 60)

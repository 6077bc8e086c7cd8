add_executable(frameplan_model_tests
  fit_test.cpp
  models_file_test.cpp
  reference_dataset_test.cpp)
target_link_libraries(frameplan_model_tests PRIVATE
  frameplan_model GTest::gtest_main nlohmann_json::nlohmann_json frameplan_options)
target_compile_definitions(frameplan_model_tests PRIVATE
  FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(frameplan_model_tests DISCOVERY_TIMEOUT 60)

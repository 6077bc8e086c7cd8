add_executable(frameplan_model_tests
  calibration_test.cpp
  transfer_test.cpp
  plan_test.cpp
  fit_test.cpp
  mesh_features_test.cpp
  models_file_test.cpp
  reference_dataset_test.cpp
  work_features_test.cpp)
target_link_libraries(frameplan_model_tests PRIVATE
  frameplan_model GTest::gtest_main nlohmann_json::nlohmann_json frameplan_options)
# The renderer's and the simulation's headers (not their libraries): work_features_test.cpp
# pins the model's illumination-low light cap to the default in
# render/lighting/illumination.h and its GPU grid buckets to render/physics/gpu_world.h.
target_include_directories(frameplan_model_tests PRIVATE
  $<TARGET_PROPERTY:frameplan_render,INTERFACE_INCLUDE_DIRECTORIES>
  $<TARGET_PROPERTY:frameplan_sim,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(frameplan_model_tests PRIVATE
  FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(frameplan_model_tests DISCOVERY_TIMEOUT 60)

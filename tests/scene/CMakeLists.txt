add_executable(frameplan_scene_tests
  catalog_test.cpp
  scene_json_test.cpp
  features_test.cpp
  layout_test.cpp)
target_link_libraries(frameplan_scene_tests PRIVATE
  frameplan_scene GTest::gtest_main frameplan_options)
target_compile_definitions(frameplan_scene_tests PRIVATE
  FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(frameplan_scene_tests DISCOVERY_TIMEOUT 60)

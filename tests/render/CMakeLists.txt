# frameplan_render_tests: real GL contexts (OSMesa and EGL on llvmpipe), no mocks.
add_executable(frameplan_render_tests
  cpu_cube_renderer_test.cpp
  distance_map_test.cpp
  image_metrics_test.cpp
  golden_test.cpp
  groupings_accuracy_test.cpp
  groupings_counters_test.cpp
  groupings_golden_test.cpp
  groupings_hard_cases_test.cpp
  groupings_with_shadows_test.cpp
  mesh_test.cpp
  mesh_properties_test.cpp
  platform_test.cpp
  renderer_test.cpp
  run_test.cpp
  shadows_accuracy_test.cpp
  shadows_family_test.cpp
  shadows_hard_cases_test.cpp
  shadows_kernels_test.cpp
  shadows_render_test.cpp
  visible_objects_test.cpp)
target_link_libraries(frameplan_render_tests PRIVATE
  frameplan_render GTest::gtest_main nlohmann_json::nlohmann_json frameplan_options)
# White-box: the test shadow technique in renderer_test.cpp draws with the GL table.
target_include_directories(frameplan_render_tests PRIVATE "${CMAKE_SOURCE_DIR}/render/src")
target_compile_definitions(frameplan_render_tests PRIVATE
  FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(frameplan_render_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")

# GPU particles and physics against the CPU paths: frameplan_gpu_sim_tests.
include("${CMAKE_CURRENT_SOURCE_DIR}/gpu_sim_tests.cmake")

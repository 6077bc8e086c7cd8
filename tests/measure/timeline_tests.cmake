# frameplan_timeline_tests: timelines read and run in the real renderer, and the frame
# harness's instances (OSMesa llvmpipe,
# small resolutions), so apart from frameplan_measure_tests, which do not link GL.
# Included from tests/measure/CMakeLists.txt.
add_executable(frameplan_timeline_tests "${CMAKE_CURRENT_LIST_DIR}/timeline_test.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/frame_harness_test.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/map_size_bench_test.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/ruler_test.cpp")
target_link_libraries(frameplan_timeline_tests PRIVATE
  frameplan_harness frameplan_render GTest::gtest_main nlohmann_json::nlohmann_json frameplan_options)
target_compile_definitions(frameplan_timeline_tests PRIVATE FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(frameplan_timeline_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/render/lsan.supp")

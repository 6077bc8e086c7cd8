add_executable(frameplan_measure_tests
  stats_test.cpp
  perf_db_test.cpp
  heap_test.cpp
  sweep_test.cpp
  system_monitor_test.cpp
  host_probe_test.cpp)
target_link_libraries(frameplan_measure_tests PRIVATE
  frameplan_measure GTest::gtest_main nlohmann_json::nlohmann_json PkgConfig::SQLITE3
  frameplan_options)
gtest_discover_tests(frameplan_measure_tests DISCOVERY_TIMEOUT 60)
target_compile_definitions(frameplan_measure_tests PRIVATE FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Timelines in the real renderer: frameplan_timeline_tests.
include("${CMAKE_CURRENT_SOURCE_DIR}/timeline_tests.cmake")

# End-to-end tests of the frameplan executable: exit statuses, messages, --json.
add_executable(frameplan_cli_tests cli_test.cpp)
target_link_libraries(frameplan_cli_tests PRIVATE
  GTest::gtest_main nlohmann_json::nlohmann_json frameplan_options)
target_compile_definitions(frameplan_cli_tests PRIVATE
  FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FRAMEPLAN_BIN="$<TARGET_FILE:frameplan>")
add_dependencies(frameplan_cli_tests frameplan)
# measure/heap.h's compile-time kHeapCanBeKept only (the tests run the executable).
target_include_directories(frameplan_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/measure/include)
gtest_discover_tests(frameplan_cli_tests DISCOVERY_TIMEOUT 60)

# A killed sweep resumes with nothing lost or twice.
add_executable(frameplan_bench_tests bench_resume_test.cpp)
target_link_libraries(frameplan_bench_tests PRIVATE GTest::gtest_main frameplan_options)
target_compile_definitions(frameplan_bench_tests PRIVATE FRAMEPLAN_BIN="$<TARGET_FILE:frameplan>")
add_dependencies(frameplan_bench_tests frameplan)
gtest_discover_tests(frameplan_bench_tests DISCOVERY_TIMEOUT 60)

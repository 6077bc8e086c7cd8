# End-to-end tests of the frameplan executable: exit statuses, messages, --json.
add_executable(frameplan_cli_tests cli_test.cpp)
target_link_libraries(frameplan_cli_tests PRIVATE
  GTest::gtest_main nlohmann_json::nlohmann_json frameplan_options)
target_compile_definitions(frameplan_cli_tests PRIVATE
  FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FRAMEPLAN_BIN="$<TARGET_FILE:frameplan>")
add_dependencies(frameplan_cli_tests frameplan)
gtest_discover_tests(frameplan_cli_tests DISCOVERY_TIMEOUT 60)

add_executable(frameplan_validate_tests validate_test.cpp decide_test.cpp tune_test.cpp live_test.cpp)
target_link_libraries(frameplan_validate_tests PRIVATE
  frameplan_validate GTest::gtest_main frameplan_options)
target_compile_definitions(frameplan_validate_tests PRIVATE FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(frameplan_validate_tests DISCOVERY_TIMEOUT 60)

# The report: claims, tables, figures and the report folder.
add_executable(frameplan_report_tests
  claims_verdicts_test.cpp
  thresholds_test.cpp
  tables_regenerated_test.cpp
  figures_gnuplot_test.cpp
  report_folder_test.cpp
  report_plan_test.cpp)
target_link_libraries(frameplan_report_tests PRIVATE
  frameplan_validate GTest::gtest_main frameplan_options)
target_compile_definitions(frameplan_report_tests PRIVATE FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(frameplan_report_tests DISCOVERY_TIMEOUT 60)
# The page in headless Chromium: every image loads, no link is broken (77: no chromium).
add_test(NAME report_page_in_chromium
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/check_report_page.sh" "$<TARGET_FILE:frameplan>")
set_tests_properties(report_page_in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)

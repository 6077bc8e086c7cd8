# frameplan_fuzzy_tests: every tests/fuzzy/*_test.cpp (the knowledge-base test joins by
# the glob). fuzzylite is linked here only, as the peer the engine is compared against.
file(GLOB frameplan_fuzzy_test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
add_executable(frameplan_fuzzy_tests ${frameplan_fuzzy_test_sources})
target_link_libraries(frameplan_fuzzy_tests PRIVATE
  GTest::gtest_main frameplan_fuzzy PkgConfig::FUZZYLITE nlohmann_json::nlohmann_json frameplan_options)
target_compile_definitions(frameplan_fuzzy_tests PRIVATE FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(frameplan_fuzzy_tests DISCOVERY_TIMEOUT 60)

if(FRAMEPLAN_BUILD_FUZZERS)
  # libFuzzer target for the FCL reader (scripts/fuzz.sh builds and runs it with clang).
  add_executable(frameplan_fcl_reader_fuzzer fcl_reader_fuzzer.cpp)
  target_compile_options(frameplan_fcl_reader_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(frameplan_fcl_reader_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(frameplan_fcl_reader_fuzzer PRIVATE frameplan_fuzzy frameplan_options)
endif()

# Quality grouping microbenchmarks (CLAIMS.md SQ, LI, RR, PP, C7-C9, C12). Included
# from measure/CMakeLists.txt with `include("${CMAKE_CURRENT_SOURCE_DIR}/groupings_benchmarks.cmake")`.
add_executable(groupings_benchmark "${CMAKE_CURRENT_LIST_DIR}/benchmarks/groupings_benchmark.cpp")
target_link_libraries(groupings_benchmark PRIVATE frameplan_render frameplan_measure benchmark::benchmark
  frameplan_options)

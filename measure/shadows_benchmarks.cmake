# Shadow algorithm microbenchmarks (CLAIMS.md SH, C1-C6). Included from
# measure/CMakeLists.txt with `include("${CMAKE_CURRENT_SOURCE_DIR}/shadows_benchmarks.cmake")`.
add_executable(shadows_benchmark "${CMAKE_CURRENT_LIST_DIR}/benchmarks/shadows_benchmark.cpp")
target_link_libraries(shadows_benchmark PRIVATE frameplan_render frameplan_measure benchmark::benchmark
  frameplan_options)

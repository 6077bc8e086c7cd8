# The CPU cube map of reflection.medium (CLAIMS.md RR, C9). Included from
# measure/CMakeLists.txt with `include("${CMAKE_CURRENT_SOURCE_DIR}/cpu_cube_benchmarks.cmake")`.
add_executable(cpu_cube_benchmark "${CMAKE_CURRENT_LIST_DIR}/benchmarks/cpu_cube_benchmark.cpp")
target_link_libraries(cpu_cube_benchmark PRIVATE frameplan_render benchmark::benchmark frameplan_options)

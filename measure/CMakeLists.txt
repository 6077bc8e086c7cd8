# Google Benchmark binaries (FRAMEPLAN_BUILD_BENCHMARKS). Peers run in the same binary and
# the same run as ours, so ratios hold on a noisy machine.

# frameplan's Mamdani engine against fuzzylite 6 on the same FCL (thesis 5.2 selector).
add_executable(frameplan_fuzzy_benchmark benchmarks/fuzzy_benchmark.cpp)
target_link_libraries(frameplan_fuzzy_benchmark PRIVATE
  benchmark::benchmark frameplan_fuzzy frameplan_model PkgConfig::FUZZYLITE frameplan_options)
target_compile_definitions(frameplan_fuzzy_benchmark PRIVATE FRAMEPLAN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Physics and particle microbenchmarks with Bullet as the peer.
include("${CMAKE_CURRENT_SOURCE_DIR}/sim_benchmarks.cmake")
include("${CMAKE_CURRENT_SOURCE_DIR}/gpu_sim_benchmarks.cmake")

# The shadow algorithms and their CPU kernels.
include("${CMAKE_CURRENT_SOURCE_DIR}/shadows_benchmarks.cmake")

# The shading, illumination, reflection and post-processing groupings.
include("${CMAKE_CURRENT_SOURCE_DIR}/groupings_benchmarks.cmake")

# The CPU cube map of reflection.medium.
include("${CMAKE_CURRENT_SOURCE_DIR}/cpu_cube_benchmarks.cmake")

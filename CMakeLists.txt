cmake_minimum_required(VERSION 3.25)
project(frameplan VERSION 0.1.0 LANGUAGES CXX)

# frameplan: rendering algorithms, their benchmarks, fitted cost models, the thesis's
# fuzzy selector and a validator. See docs/design.md (the module table below follows it).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FRAMEPLAN_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(FRAMEPLAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FRAMEPLAN_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FRAMEPLAN_BUILD_BENCHMARKS "Build the Google Benchmark binaries in measure/" ON)
option(FRAMEPLAN_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)

find_program(FRAMEPLAN_CCACHE ccache)
if(FRAMEPLAN_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${FRAMEPLAN_CCACHE}")
endif()

# Warnings and sanitizers apply to our targets only, through this interface library.
add_library(frameplan_options INTERFACE)
target_compile_options(frameplan_options INTERFACE -Wall -Wextra -Wpedantic)
if(FRAMEPLAN_WERROR)
  target_compile_options(frameplan_options INTERFACE -Werror)
endif()
if(FRAMEPLAN_SANITIZE)
  target_compile_options(frameplan_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(frameplan_options INTERFACE -fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(FrameplanDeps)

add_subdirectory(model/scene)
add_subdirectory(fuzzy)
add_subdirectory(render)
add_subdirectory(sim)
include(measure/frameplan_measure.cmake)
add_subdirectory(model)
add_subdirectory(validate)
add_subdirectory(cli)

if(FRAMEPLAN_BUILD_BENCHMARKS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/measure/CMakeLists.txt")
  add_subdirectory(measure)
endif()

if(FRAMEPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

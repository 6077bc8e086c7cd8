# Finds every third-party dependency once, with a message that names the Debian package
# to install when one is missing (scripts/setup.sh installs them all).

function(frameplan_missing what package)
  message(FATAL_ERROR
    "frameplan: ${what} not found. Install the Debian package '${package}' "
    "(or run scripts/setup.sh, which installs everything the project needs).")
endfunction()

find_package(nlohmann_json 3.10 QUIET)
if(NOT nlohmann_json_FOUND)
  frameplan_missing("nlohmann-json" "nlohmann-json3-dev")
endif()

find_package(CLI11 QUIET CONFIG)
if(NOT CLI11_FOUND)
  frameplan_missing("CLI11" "libcli11-dev")
endif()

find_package(glm QUIET CONFIG)
if(NOT glm_FOUND)
  frameplan_missing("GLM" "libglm-dev")
endif()

if(FRAMEPLAN_BUILD_TESTS)
  find_package(GTest QUIET)
  if(NOT GTest_FOUND)
    frameplan_missing("GoogleTest" "libgtest-dev and libgmock-dev")
  endif()
  include(GoogleTest)
  find_package(PkgConfig QUIET)
  if(NOT PkgConfig_FOUND)
    frameplan_missing("pkg-config" "pkg-config")
  endif()
  # fuzzylite is the peer the fuzzy engine is compared against: tests and benchmarks only.
  pkg_check_modules(FUZZYLITE QUIET IMPORTED_TARGET fuzzylite)
  if(NOT FUZZYLITE_FOUND)
    frameplan_missing("fuzzylite" "libfuzzylite-dev")
  endif()
endif()

if(FRAMEPLAN_BUILD_BENCHMARKS)
  find_package(benchmark QUIET CONFIG)
  if(NOT benchmark_FOUND)
    frameplan_missing("Google Benchmark" "libbenchmark-dev")
  endif()
endif()

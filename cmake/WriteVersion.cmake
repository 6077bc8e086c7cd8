# Run at every build (cli/CMakeLists.txt): writes OUT with the current git revision,
# touching it only when the text changes so nothing recompiles needlessly.
set(revision "unknown")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(
    COMMAND "${GIT_EXECUTABLE}" describe --always --dirty --abbrev=12
    WORKING_DIRECTORY "${SOURCE_DIR}"
    OUTPUT_VARIABLE git_out OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
    RESULT_VARIABLE git_rc)
  if(git_rc EQUAL 0 AND git_out)
    set(revision "${git_out}")
  endif()
endif()
set(text "#pragma once\n#define FRAMEPLAN_VERSION \"${VERSION}\"\n#define FRAMEPLAN_GIT_REVISION \"${revision}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT "${old}" STREQUAL "${text}")
  file(WRITE "${OUT}" "${text}")
endif()

# One GoogleTest executable per module, registered with CTest.
add_subdirectory(scene)
add_subdirectory(cli)
add_subdirectory(measure)
add_subdirectory(model)
add_subdirectory(fuzzy)
add_subdirectory(render)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt" AND NOT "sim" IN_LIST FRAMEPLAN_INTERIM_SKIP)  # interim, see cli/
  add_subdirectory(sim)
endif()

# One GoogleTest executable per module, registered with CTest.
add_subdirectory(scene)
add_subdirectory(cli)
add_subdirectory(measure)
add_subdirectory(model)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/fuzzy/CMakeLists.txt" AND NOT "fuzzy" IN_LIST FRAMEPLAN_INTERIM_SKIP)  # interim, see cli/
  add_subdirectory(fuzzy)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt" AND NOT "render" IN_LIST FRAMEPLAN_INTERIM_SKIP)  # interim, see cli/
  add_subdirectory(render)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt" AND NOT "sim" IN_LIST FRAMEPLAN_INTERIM_SKIP)  # interim, see cli/
  add_subdirectory(sim)
endif()

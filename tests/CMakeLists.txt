# One GoogleTest executable per module, registered with CTest.
add_subdirectory(scene)
add_subdirectory(cli)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/fuzzy/CMakeLists.txt")  # interim, see cli/
  add_subdirectory(fuzzy)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt")  # interim, see cli/
  add_subdirectory(render)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/sim/CMakeLists.txt")  # interim, see cli/
  add_subdirectory(sim)
endif()

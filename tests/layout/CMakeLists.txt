# The module graph of docs/design.md, checked against every include of the tree, and the
# checker itself on a small repository of breaches.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layout_includes_follow_the_design
  COMMAND ${Python3_EXECUTABLE} "${CMAKE_SOURCE_DIR}/scripts/check_layout.py" "${CMAKE_SOURCE_DIR}")
add_test(NAME layout_check_names_each_breach
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/check_layout_test.sh" "${CMAKE_SOURCE_DIR}/scripts/check_layout.py")

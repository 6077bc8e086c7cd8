# The README and docs/: every command they show parses with the real executable (and the
# quick ones run), the README stays a front door, and the checker names a broken command.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
# The documentation's own check runs in the release build alone: under the sanitizers it
# would repeat the same commands many times slower and find nothing the release run does not.
if(NOT FRAMEPLAN_SANITIZE)
  add_test(NAME docs_commands_parse_and_run
    COMMAND ${Python3_EXECUTABLE} "${CMAKE_CURRENT_SOURCE_DIR}/check_doc_commands.py" "$<TARGET_FILE:frameplan>"
            "${CMAKE_SOURCE_DIR}")
  set_tests_properties(docs_commands_parse_and_run PROPERTIES TIMEOUT 600)
endif()
add_test(NAME docs_check_names_each_broken_command
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/check_doc_commands_test.sh" "${CMAKE_CURRENT_SOURCE_DIR}/check_doc_commands.py"
          "$<TARGET_FILE:frameplan>")
# At most 150 lines: what frameplan is, the set-up, a tour, the subcommands, the documents.
add_test(NAME docs_readme_is_a_front_door
  COMMAND bash -c "test $(wc -l < '${CMAKE_SOURCE_DIR}/README.md') -le 150")

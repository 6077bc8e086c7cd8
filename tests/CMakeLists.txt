# One GoogleTest executable per module, registered with CTest.
add_subdirectory(scene)
add_subdirectory(cli)
add_subdirectory(measure)
add_subdirectory(model)
add_subdirectory(validate)
add_subdirectory(fuzzy)
add_subdirectory(render)
add_subdirectory(sim)

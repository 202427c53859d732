add_subdirectory(render)
add_subdirectory(accuracy)
add_subdirectory(bench)

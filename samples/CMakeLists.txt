add_subdirectory(render)
add_subdirectory(accuracy)
add_subdirectory(bench)
add_subdirectory(viewer)

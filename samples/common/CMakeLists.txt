# What the command-line tools share (exit codes, errors, progress, option values): not the engine's.
add_library(dao_tool STATIC tool.cpp)
target_link_libraries(dao_tool PUBLIC dao_engine)
target_include_directories(dao_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CLI11_INCLUDE_DIR})
target_compile_options(dao_tool PRIVATE -Wall -Wextra)

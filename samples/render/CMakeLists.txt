add_executable(dao-render main.cpp)
target_link_libraries(dao-render PRIVATE dao_tool nlohmann_json::nlohmann_json)
target_include_directories(dao-render PRIVATE ${CLI11_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/samples/common)
target_compile_options(dao-render PRIVATE -Wall -Wextra)

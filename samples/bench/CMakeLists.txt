add_executable(dao-bench main.cpp versus.cpp roofline.cpp depth_maps.cpp)
target_link_libraries(dao-bench PRIVATE dao_tool nlohmann_json::nlohmann_json)
target_include_directories(dao-bench PRIVATE ${CLI11_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/samples/common)
target_compile_options(dao-bench PRIVATE -Wall -Wextra)

add_executable(dao-accuracy main.cpp)
target_link_libraries(dao-accuracy PRIVATE dao_tool nlohmann_json::nlohmann_json)
target_include_directories(dao-accuracy PRIVATE ${CLI11_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/samples/common)
target_compile_options(dao-accuracy PRIVATE -Wall -Wextra)

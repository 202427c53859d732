find_package(GTest REQUIRED)
include(GoogleTest)

# Unit and GPU tests in one binary; every GPU test runs with validation + synchronization
# validation and fails on any message (tests/test_support.h, GpuTest).
file(GLOB DAO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(NOT TARGET dao-viewer)
  list(REMOVE_ITEM DAO_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_viewer.cpp)
endif()
add_executable(dao_tests ${DAO_TEST_SOURCES})
target_link_libraries(dao_tests PRIVATE dao_tool dao_engine TinyGLTF::TinyGLTF ${OSD_CPU_LIBRARY} GTest::gtest
                                        nlohmann_json::nlohmann_json ${STB_LIBRARY} draco::draco meshoptimizer::meshoptimizer)
target_include_directories(dao_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${OSD_INCLUDE_DIR})
target_compile_definitions(dao_tests PRIVATE
  DAO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DAO_RENDER_EXE="$<TARGET_FILE:dao-render>"
  DAO_BENCH_EXE="$<TARGET_FILE:dao-bench>"
  DAO_ACCURACY_EXE="$<TARGET_FILE:dao-accuracy>")
add_dependencies(dao_tests dao-render dao-bench dao-accuracy)
if(TARGET dao-viewer)
  target_compile_definitions(dao_tests PRIVATE DAO_VIEWER_EXE="$<TARGET_FILE:dao-viewer>")
  add_dependencies(dao_tests dao-viewer)
endif()
target_compile_options(dao_tests PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
if(DAO_SANITIZE)  # tests/test_main.cpp refuses to build a sanitized binary without its leak check
  target_compile_definitions(dao_tests PRIVATE DAO_SANITIZED_BUILD)
endif()
gtest_discover_tests(dao_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

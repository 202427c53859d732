cmake_minimum_required(VERSION 3.22)
project(dao LANGUAGES C CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Contract: every tool lands in <build dir>/bin whatever the build directory is.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(DAO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DAO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DAO_BUILD_TOOLS "Build dao-render, dao-bench, dao-viewer, dao-accuracy" ON)
option(DAO_FUZZ "Build the libFuzzer target (needs clang; see scripts/fuzz.sh)" OFF)

if(DAO_FUZZ)
  # Coverage instrumentation and sanitizers for everything; the fuzz target links libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(DAO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies (Debian packages, see third_party_notes.md) ----
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(embree 3 REQUIRED)
find_package(draco REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(CLI11 QUIET)
find_package(glfw3 QUIET)
# Debian 12's OpenSubdiv CMake config names static libraries the package does not ship.
find_library(OSD_CPU_LIBRARY osdCPU REQUIRED)
find_path(OSD_INCLUDE_DIR opensubdiv/version.h REQUIRED)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_library(STB_LIBRARY stb REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

# ---- shaders: GLSL -> SPIR-V at build time, embedded into the engine as uint32_t arrays ----
add_subdirectory(shaders)

# ---- engine library ----
add_subdirectory(engine)

# ---- tools ----
if(DAO_BUILD_TOOLS)
  add_subdirectory(samples)
endif()

if(DAO_BUILD_TESTS AND DAO_BUILD_TOOLS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(DAO_FUZZ)
  add_executable(dao_fuzz_gltf tests/fuzz/fuzz_gltf.cpp)
  target_link_libraries(dao_fuzz_gltf PRIVATE dao_engine)
  target_link_options(dao_fuzz_gltf PRIVATE -fsanitize=fuzzer)
endif()

# Every .cpp under src/ (gpu/, scene/, refine/, occlusion/, render/, io/) is part of the engine.
file(GLOB_RECURSE DAO_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dao_engine STATIC ${DAO_ENGINE_SOURCES})
target_include_directories(dao_engine PUBLIC include ${OSD_INCLUDE_DIR} ${STB_INCLUDE_DIR})
target_link_libraries(dao_engine
  PUBLIC Vulkan::Vulkan glm::glm dao_shader_headers
  PRIVATE TinyGLTF::TinyGLTF ${OSD_CPU_LIBRARY} ${STB_LIBRARY} embree draco::draco meshoptimizer::meshoptimizer)
target_compile_options(dao_engine PRIVATE -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> -Wno-missing-field-initializers)

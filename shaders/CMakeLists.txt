# Compiles every shader to SPIR-V at build time and wraps it as a C header (uint32_t array named
# <stem>_<stage>_spv, e.g. skin_comp_spv), so the tools carry their shaders and run from anywhere.
set(DAO_SHADERS skin.comp stencil.comp disks.comp refit.comp occlusion.comp carry.comp order.comp roofline_direct.comp roofline_shared.comp shade.vert shade.frag depth_map.vert depth_visibility.comp)
set(DAO_SHADER_OUT ${CMAKE_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${DAO_SHADER_OUT})

set(headers)
foreach(src ${DAO_SHADERS})
  string(REPLACE "." "_" var ${src})
  set(out ${DAO_SHADER_OUT}/${var}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND Vulkan::glslangValidator -V --target-env vulkan1.3 --vn ${var}_spv
            -I${CMAKE_CURRENT_SOURCE_DIR} -o ${out} ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src} ${CMAKE_CURRENT_SOURCE_DIR}/shared.h ${CMAKE_CURRENT_SOURCE_DIR}/roofline.glsl
    COMMENT "glslangValidator ${src}"
    VERBATIM)
  list(APPEND headers ${out})
endforeach()

# Variants: a shader compiled again with a macro defined ("source variant MACRO"), as
# <stem>_<stage>_<variant>_spv.
set(DAO_SHADER_VARIANTS "shade.vert indirect DAO_SHADE_WITH_INDIRECT" "shade.frag indirect DAO_SHADE_WITH_INDIRECT")
foreach(entry ${DAO_SHADER_VARIANTS})
  separate_arguments(parts UNIX_COMMAND "${entry}")
  list(GET parts 0 src)
  list(GET parts 1 variant)
  list(GET parts 2 macro)
  string(REPLACE "." "_" var ${src})
  set(var ${var}_${variant})
  set(out ${DAO_SHADER_OUT}/${var}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND Vulkan::glslangValidator -V --target-env vulkan1.3 --vn ${var}_spv -D${macro}
            -I${CMAKE_CURRENT_SOURCE_DIR} -o ${out} ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src} ${CMAKE_CURRENT_SOURCE_DIR}/shared.h
    COMMENT "glslangValidator ${src} (${variant})"
    VERBATIM)
  list(APPEND headers ${out})
endforeach()

add_custom_target(dao_shaders DEPENDS ${headers})
add_library(dao_shader_headers INTERFACE)
add_dependencies(dao_shader_headers dao_shaders)
target_include_directories(dao_shader_headers INTERFACE ${DAO_SHADER_OUT} ${CMAKE_CURRENT_SOURCE_DIR})

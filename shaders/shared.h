// dao: structs and constants shared by C++ and GLSL, written once.
//
// Included by every shader (GL_GOOGLE_include_directive) and by the engine's C++ code. All storage
// buffers use std430 with members packed into 16-byte vectors, so the C++ and GLSL layouts agree;
// engine/src/gpu/shared_layout.cpp static_asserts the sizes and offsets.
#ifndef DAO_SHARED_H
#define DAO_SHARED_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace dao::shader {
using uint = uint32_t;
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
using mat4 = glm::mat4;
#endif

// Workgroup size of every 1-D compute pass.
#define DAO_GROUP_SIZE 64

// A triangle face stored in a uvec4 has this in .w (quads use all four).
#define DAO_NO_VERTEX 0xFFFFFFFFu

// Shading modes of the raster pass (dao-render --mode).
#define DAO_MODE_SHADED 0u
#define DAO_MODE_NORMALS 1u

// One control-cage vertex in the bind pose. joints index the scene-wide joint palette (each
// instance's joints are offset by its palette base), weights sum to 1.
struct CageVertex {
    vec4 restPosition;  // xyz, w = 1
    uvec4 joints;
    vec4 weights;
};

// Refined vertex i = sum over k in [begin, begin + count) of stencilWeights[k] * cage[stencilSources[k]].
struct StencilRange {
    uint begin;
    uint count;
};

// Faces adjacent to a refined vertex: adjacentFaces[begin .. begin + count).
struct AdjacencyRange {
    uint begin;
    uint count;
};

// A disk of Bunnell's method: one per refined vertex, rebuilt from the deformed surface each frame.
// area = sum over adjacent faces of faceArea / faceVertexCount.
struct Disk {
    vec4 positionArea;  // xyz position, w area
    vec4 normal;        // xyz unit normal (area-weighted face normals), w unused
};

struct SkinPush {
    uint vertexCount;
};

struct StencilPush {
    uint refinedCount;
};

struct DisksPush {
    uint vertexCount;
};

struct ShadePush {
    mat4 viewProjection;
    vec4 cameraPosition;  // xyz
    vec4 lightDirection;  // xyz unit vector towards the key light
    uint mode;
};

#ifdef __cplusplus
}  // namespace dao::shader
#endif

#endif  // DAO_SHARED_H

// Compile-time checks that the C++ view of shaders/shared.h matches std430 in GLSL.
#include <cstddef>

#include "shared.h"

namespace dao::shader {

static_assert(sizeof(CageVertex) == 48 && offsetof(CageVertex, joints) == 16 && offsetof(CageVertex, weights) == 32);
static_assert(sizeof(StencilRange) == 8 && offsetof(StencilRange, count) == 4);
static_assert(sizeof(AdjacencyRange) == 8 && offsetof(AdjacencyRange, count) == 4);
static_assert(sizeof(BruteState) == 160 && offsetof(BruteState, farBins) == 32 && offsetof(BruteState, nearBins) == 96);
static_assert(DAO_BINS == 16, "BruteState holds 16 bins");
static_assert(DAO_BLEND_DEPTH == 4, "shaders/occlusion.comp names 4 blend slots");
static_assert(sizeof(Disk) == 32 && offsetof(Disk, normal) == 16);
static_assert(sizeof(DiskNode) == 48 && offsetof(DiskNode, links) == 32);
static_assert(sizeof(glm::uvec4) == 16 && sizeof(mat4) == 64);
static_assert(offsetof(ShadePush, cameraPosition) == 64 && offsetof(ShadePush, lightDirection) == 80 &&
              offsetof(ShadePush, mode) == 96);
static_assert(sizeof(ShadePush) <= 128, "push constants must fit the guaranteed 128 bytes");

}  // namespace dao::shader

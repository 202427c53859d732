// Compile-time checks that the C++ view of shaders/shared.h matches std430 in GLSL: the size and
// the offsets of every struct the shaders share (storage buffer elements and push constants).
#include <cstddef>

#include "shared.h"

namespace dao::shader {

static_assert(sizeof(CageVertex) == 48 && offsetof(CageVertex, joints) == 16 && offsetof(CageVertex, weights) == 32);
static_assert(sizeof(StencilRange) == 8 && offsetof(StencilRange, count) == 4);
static_assert(sizeof(InfluenceRange) == 8 && sizeof(Influence) == 8 && offsetof(Influence, weight) == 4);
static_assert(sizeof(MorphRange) == 8 && offsetof(MorphRange, count) == 4);
static_assert(sizeof(MorphDelta) == 16 && offsetof(MorphDelta, target) == 12);
static_assert(sizeof(AdjacencyRange) == 8 && offsetof(AdjacencyRange, count) == 4);
static_assert(sizeof(BruteState) == 544 && offsetof(BruteState, farCells) == 32 && offsetof(BruteState, nearCells) == 288);
static_assert(DAO_BINS == 16 && DAO_CELL_VECTORS == 16, "BruteState holds 16 bins or 64 cells");
static_assert(DAO_BLEND_DEPTH == 4, "shaders/occlusion.comp names 4 blend slots");
static_assert(sizeof(Disk) == 32 && offsetof(Disk, normal) == 16);
static_assert(sizeof(DiskNode) == 64 && offsetof(DiskNode, normalRadius) == 16 && offsetof(DiskNode, links) == 32 &&
              offsetof(DiskNode, accessibility) == 48);
static_assert(sizeof(glm::uvec4) == 16 && sizeof(mat4) == 64);
static_assert(offsetof(ShadePush, cameraPosition) == 64 && offsetof(ShadePush, lightDirection) == 80 &&
              offsetof(ShadePush, mode) == 96);
static_assert(sizeof(Occlusion) == 16);
static_assert(sizeof(SurfacePoint) == 32 && offsetof(SurfacePoint, uv) == 8 && offsetof(SurfacePoint, color) == 16);
// Push constants: scalars only (4 bytes each, std430 offsets = C++ offsets), the sizes the
// pipelines are created with, and within the 128 bytes every device guarantees.
static_assert(sizeof(SkinPush) == 4 && sizeof(StencilPush) == 4 && sizeof(DisksPush) == 4);
static_assert(sizeof(RefitPush) == 20 && offsetof(RefitPush, mode) == 12 && offsetof(RefitPush, bounce) == 16);
static_assert(sizeof(OcclusionPush) == 96 && offsetof(OcclusionPush, darkThreshold) == 84 && offsetof(OcclusionPush, darkTo) == 92 &&
              offsetof(OcclusionPush, clusterNormals) == 76 && offsetof(OcclusionPush, cellFootprint) == 80 && offsetof(OcclusionPush, horizonScale) == 68 && offsetof(OcclusionPush, edgeScale) == 72 && offsetof(OcclusionPush, horizonCull) == 64 && offsetof(OcclusionPush, iterationLimit) == 60 && offsetof(OcclusionPush, threshold) == 24 &&
              offsetof(OcclusionPush, listed) == 52 && offsetof(OcclusionPush, lodBand) == 56);
static_assert(sizeof(OrderPush) == 12 && offsetof(OrderPush, sort) == 4 && offsetof(OrderPush, refine) == 8);
static_assert(sizeof(RooflinePush) == 8 && sizeof(CarryPush) == 16 && offsetof(CarryPush, tolerance) == 8 && offsetof(CarryPush, plain) == 12);
static_assert(sizeof(ShadePush) == 112 && offsetof(ShadePush, vertexCount) == 104 && offsetof(ShadePush, indirect) == 108);
static_assert(sizeof(DepthMapView) == 80 && offsetof(DepthMapView, direction) == 64 && sizeof(DepthSum) == 32);
static_assert(sizeof(DepthMapPush) == 4 && sizeof(DepthVisibilityPush) == 32 && offsetof(DepthVisibilityPush, slopeBias) == 28);
static_assert(sizeof(ShadePush) <= 128 && sizeof(OcclusionPush) <= 128, "push constants must fit the guaranteed 128 bytes");

}  // namespace dao::shader

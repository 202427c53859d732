// Disks pass: shaders/disks.comp.
#include "dao/passes.h"
#include "disks_comp.h"

namespace dao {

DisksPass::DisksPass(gpu::Context& context, const gpu::Buffer& refined, const gpu::Buffer& faces,
                     const gpu::Buffer& ranges, const gpu::Buffer& adjacentFaces, const gpu::Buffer& ownedRanges,
                     const gpu::Buffer& ownedPolygons, const gpu::Buffer& disks, uint32_t vertexCount)
    : pipeline_(context, disks_comp_spv, sizeof(disks_comp_spv), DAO_DISKS_BINDINGS, sizeof(shader::DisksPush), {},
                ((1u << DAO_DISKS_BINDINGS) - 1u) & ~(1u << DAO_DISKS_DISKS)),  // every input a texel view
      set_(pipeline_.makeSet({{DAO_DISKS_REFINED, &refined, VK_FORMAT_R32G32B32A32_SFLOAT},
                              {DAO_DISKS_FACES, &faces, VK_FORMAT_R32G32B32A32_UINT},
                              {DAO_DISKS_RANGES, &ranges, VK_FORMAT_R32G32_UINT},
                              {DAO_DISKS_ADJACENT_FACES, &adjacentFaces, VK_FORMAT_R32_UINT},
                              {DAO_DISKS_OWNED_RANGES, &ownedRanges, VK_FORMAT_R32G32_UINT},
                              {DAO_DISKS_OWNED_POLYGONS, &ownedPolygons, VK_FORMAT_R32G32B32A32_UINT},
                              {DAO_DISKS_DISKS, &disks}})) {
    push_.vertexCount = vertexCount;
}

void DisksPass::record(VkCommandBuffer cmd) { pipeline_.dispatch(cmd, set_, &push_, push_.vertexCount); }

}  // namespace dao

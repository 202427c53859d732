// dao: the GPU passes, one class per pass, each owning its pipeline and descriptor set. A pass
// is recorded with record(cmd); the caller (Renderer::recordFrame) places the barriers between them.
#pragma once

#include <cstdint>

#include "dao/gpu.h"
#include "shared.h"

namespace dao {

/// Skin (compute): skinned[i] = sum_j weights[i][j] * palette[joints[i][j]] * rest[i].
class SkinPass {
public:
    SkinPass(gpu::Context& context, const gpu::Buffer& cage, const gpu::Buffer& palette,
             const gpu::Buffer& skinned, uint32_t vertexCount);
    void record(VkCommandBuffer cmd);

private:
    gpu::ComputePipeline pipeline_;
    VkDescriptorSet set_;
    shader::SkinPush push_{};
};

/// Refine (compute): refined[i] = sum_k weights[k] * skinned[sources[k]] over vertex i's stencil.
class StencilPass {
public:
    StencilPass(gpu::Context& context, const gpu::Buffer& skinned, const gpu::Buffer& ranges,
                const gpu::Buffer& sources, const gpu::Buffer& weights, const gpu::Buffer& refined,
                uint32_t refinedCount);
    void record(VkCommandBuffer cmd);

private:
    gpu::ComputePipeline pipeline_;
    VkDescriptorSet set_;
    shader::StencilPush push_{};
};

/// Disks (compute): per refined vertex, position, area (1/n of each adjacent face's area) and
/// area-weighted normal, gathered over the vertex-to-face adjacency.
class DisksPass {
public:
    DisksPass(gpu::Context& context, const gpu::Buffer& refined, const gpu::Buffer& faces,
              const gpu::Buffer& ranges, const gpu::Buffer& adjacentFaces, const gpu::Buffer& disks,
              uint32_t vertexCount);
    void record(VkCommandBuffer cmd);

private:
    gpu::ComputePipeline pipeline_;
    VkDescriptorSet set_;
    shader::DisksPush push_{};
};

}  // namespace dao

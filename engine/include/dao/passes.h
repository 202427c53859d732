// dao: the GPU passes, one class per pass, each owning its pipeline and descriptor set. A pass
// is recorded with record(cmd); the caller (Renderer::recordFrame) places the barriers between them.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "dao/gpu.h"
#include "dao/occlusion.h"
#include "shared.h"

namespace dao {

/// Skin (compute): skinned[i] = sum over all its influences (four, then the extra ones) of
/// weight * palette[joint] * (rest[i] + its weighted morph displacements).
class SkinPass {
public:
    SkinPass(gpu::Context& context, const gpu::Buffer& cage, const gpu::Buffer& palette,
             const gpu::Buffer& skinned, const gpu::Buffer& morphRanges, const gpu::Buffer& morphDeltas,
             const gpu::Buffer& morphWeights, const gpu::Buffer& influenceRanges, const gpu::Buffer& influences,
             uint32_t vertexCount);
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
              const gpu::Buffer& ranges, const gpu::Buffer& adjacentFaces, const gpu::Buffer& ownedRanges,
              const gpu::Buffer& ownedPolygons, const gpu::Buffer& disks, uint32_t vertexCount);
    void record(VkCommandBuffer cmd);

private:
    gpu::ComputePipeline pipeline_;
    VkDescriptorSet set_;
    shader::DisksPush push_{};
};

/// Refit (compute): one dispatch per hierarchy level, leaves upward, a barrier between levels.
/// Mode 0 refits geometry from the disks, mode 1 the pass-1 accessibility from the receivers,
/// mode 2 (DAO_REFIT_RADIANCE_MODE) the light the disks reflect into `radiance` (per node), from
/// their albedo, the final results and, for bounce 2, the indirect light gathered before.
class RefitPass {
public:
    RefitPass(gpu::Context& context, const gpu::Buffer& disks, const gpu::Buffer& pass1, const gpu::Buffer& nodes,
              const gpu::Buffer& albedo, const gpu::Buffer& final, const gpu::Buffer& indirect,
              const gpu::Buffer& radiance, const std::vector<Hierarchy::Level>& levels);
    void record(VkCommandBuffer cmd, uint32_t mode, uint32_t bounce = 1);

private:
    gpu::ComputePipeline pipeline_;
    VkDescriptorSet set_;
    std::vector<Hierarchy::Level> levels_;
};

/// The walk a setting runs on this device: Walk::Auto is the receiver walk on CPU devices
/// (VK_PHYSICAL_DEVICE_TYPE_CPU, such as lavapipe) and the subgroup walk elsewhere.
Walk resolvedWalk(const gpu::Context& context, Walk walk);
/// "receiver" or "subgroup": the walk resolvedWalk runs.
const char* walkName(const gpu::Context& context, Walk walk);

/// Occlusion (compute): pass 1 or 2 for every receiver over the hierarchy (or brute force).
/// receiverLeaves: the leaves of the coarse receivers, ascending or, for the receiver walk, sorted
/// within each block of DAO_GROUP_SIZE (OrderPass; used with coarseReceivers).
class OcclusionPass {
public:
    OcclusionPass(gpu::Context& context, const gpu::Buffer& disks, const gpu::Buffer& nodes, const gpu::Buffer& pass1,
                  const gpu::Buffer& final, const gpu::Buffer& evaluations, const gpu::Buffer& ownedRanges,
                  const gpu::Buffer& ownedPolygons, const gpu::Buffer& frameNeighbors, const gpu::Buffer& bruteStates,
                  const gpu::Buffer& receiverLeaves, uint32_t coarseReceiverCount, const gpu::Buffer& refineList,
                  uint32_t carriedCount, const gpu::Buffer& radiance, const gpu::Buffer& indirect,
                  const gpu::Buffer& darkness, const Hierarchy& hierarchy);
    /// Brute force is recorded as ceil(leaves / DAO_BRUTE_CHUNK) dispatches with barriers between.
    /// refined: the receivers are the carry's refine list (coarse receivers), dispatched at its
    /// largest size. pass DAO_PASS_GATHER: the indirect light, walking the hierarchy whatever
    /// settings.brute says, with light from the emitters' front faces and tau everywhere (no
    /// darkThreshold). `darkness` (one float per refined vertex) feeds receiverThreshold.
    void record(VkCommandBuffer cmd, const OcclusionSettings& settings, uint32_t pass, bool refined = false);
    /// Builds the pipelines a frame with these settings records (brute force, pass 2, the gather),
    /// so that no shader compile falls inside a timed pass.
    void prepare(const OcclusionSettings& settings);

private:
    /// The pipeline of one mode (shaders/occlusion.comp's specialization constants: brute force,
    /// gather, second pass, the receiver walk, coverage cells, the clusters' leaf-normal moments), created at its first use but for pass 1's default
    /// walk: most runs use no other, and each pipeline costs a shader compile on lavapipe.
    // (plain constants: they combine with | and ?: as uint32_t)
    static constexpr uint32_t BruteForce = 1, Gather = 2, SecondPass = 4, ReceiverWalk = 8, Cells = 16, Moments = 32, ModeCount = 64;
    gpu::ComputePipeline& pipeline(uint32_t mode);
    /// ReceiverWalk when `walk` resolves to the receiver walk on this device.
    uint32_t walkMode(Walk walk) const { return resolvedWalk(context_, walk) == Walk::Receiver ? ReceiverWalk : 0u; }
    gpu::Context& context_;
    std::vector<gpu::Binding> bindings_;
    std::unique_ptr<gpu::ComputePipeline> pipelines_[ModeCount];
    VkDescriptorSet sets_[ModeCount] = {};
    /// Cells when these settings clamp per coverage cell on this hierarchy (usesCoverageCells).
    uint32_t cellsMode(const OcclusionSettings& s) const;
    /// Moments when the walk uses the clusters' leaf-normal moments (ClusterNormals::Limit, Shadow):
    /// only then does it read them (brute force walks no cluster).
    static uint32_t momentsMode(const OcclusionSettings& s) {
        return !s.brute && s.clusterNormals != ClusterNormals::Mean ? Moments : 0u;
    }
    uint32_t receivers_, coarseReceivers_, carried_, root_, leaves_;
    bool layered_;  ///< the hierarchy has buried leaves (Coverage::Auto takes the cells)
};

/// Carry (compute, coarse receivers): the receivers' results to every other refined vertex
/// (ReceiverCarry in geometry.h), in place in pass 1's or the final results.
class CarryPass {
public:
    /// evaluations: the walks' evaluation words per vertex; refineKeys: receives a key per refine
    /// list entry (OrderPass).
    CarryPass(gpu::Context& context, const gpu::Buffer& pass1, const gpu::Buffer& final, const gpu::Buffer& indirect,
              const gpu::Buffer& carried, const gpu::Buffer& ranges, const gpu::Buffer& sources,
              const gpu::Buffer& weights, const gpu::Buffer& refineList, const gpu::Buffer& evaluations,
              const gpu::Buffer& refineKeys, uint32_t carriedCount);
    enum class Target { Pass1, Final, Indirect };  ///< Indirect: plain vectors (CarryPush.plain)
    /// collect: also append the vertices to refine (carrySpread about tolerance or more, in
    /// shared.h) to the refine list, whose count the caller has zeroed, with their keys.
    void record(VkCommandBuffer cmd, Target target, bool collect = false, float tolerance = 1.0f);

private:
    gpu::ComputePipeline pipeline_;
    VkDescriptorSet pass1Set_, finalSet_, indirectSet_;
    shader::CarryPush push_{};
};

/// Receiver order (compute, coarse receivers): the coarse receivers sorted within each block of
/// DAO_GROUP_SIZE by their last walks' evaluations (shaders/order.comp), so that the lanes of a
/// subgroup walk about as long as each other. For the receiver walk on llvmpipe, where a subgroup
/// runs until its longest walk ends; the subgroup walk wants neighbours together, and gets the
/// leaves in their own order (sort false). The refine list is sorted in place by the keys the
/// carry gives its entries (their parents' evaluations in this pass: its vertices' own last counts
/// are mostly stale, and sorting by them cost more than it saved). The results do not depend on
/// the order.
class OrderPass {
public:
    /// leaves: the coarse receivers' leaves (ascending), vertices: the vertex of each, evaluations:
    /// the walks' evaluation words per vertex (read before the frame's walks overwrite them),
    /// ordered: receives the leaves in order; refineList and refineKeys: the carry's refine list
    /// (count, pairs) of at most refineCapacity entries, and a key per entry.
    OrderPass(gpu::Context& context, const gpu::Buffer& leaves, const gpu::Buffer& vertices, const gpu::Buffer& evaluations,
              const gpu::Buffer& ordered, const gpu::Buffer& refineList, const gpu::Buffer& refineKeys,
              uint32_t receiverCount, uint32_t refineCapacity);
    /// The leaves into `ordered`, sorted when `sort`, else as they are.
    void record(VkCommandBuffer cmd, bool sort);
    /// The refine list sorted in place by its keys (after the carry pass that wrote both).
    void recordRefineList(VkCommandBuffer cmd);

private:
    gpu::ComputePipeline pipeline_;
    VkDescriptorSet set_;
    uint32_t receiverCount_, refineCapacity_;
};

/// Depth maps (raster + compute), the outside-in baseline: per direction a depth-only orthographic
/// view of the refined surface (depth_map.vert), copied to a buffer; per batch of batchFor(resolution)
/// maps one lookup of every vertex (depth_visibility.comp), the last of which writes the final
/// results (accessibility, bent normal) as the occlusion passes do.
class DepthMapPass {
public:
    /// Maps per lookup: up to 16, at most 2^24 texels together (64 MiB of depths).
    static uint32_t batchFor(uint32_t resolution);
    static constexpr uint32_t kMaxResolution = 2048;
    /// positions: the refined vertices; triangles: their triangles (Refinement::triangles).
    DepthMapPass(gpu::Context& context, const gpu::Buffer& positions, const std::vector<uint32_t>& triangles,
                 const gpu::Buffer& disks, const gpu::Buffer& final, uint32_t vertexCount, uint32_t resolution);
    ~DepthMapPass();
    DepthMapPass(const DepthMapPass&) = delete;
    DepthMapPass& operator=(const DepthMapPass&) = delete;

    uint32_t resolution() const { return resolution_; }
    /// Writes the views of `directions` maps around `sphere` (before the frame is submitted).
    void prepare(uint32_t directions, glm::vec4 sphere);
    /// Every map and lookup of the prepared views; reads the refined positions and the disks.
    void record(VkCommandBuffer cmd);

private:
    void destroy();
    gpu::Context& context_;
    uint32_t resolution_, batch_, vertexCount_, indexCount_, directions_ = 0;
    gpu::Buffer triangles_, views_, depths_, sums_;
    VkImage image_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkImageView view_ = VK_NULL_HANDLE;
    VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline raster_ = VK_NULL_HANDLE;
    VkDescriptorSet rasterSet_ = VK_NULL_HANDLE;
    std::unique_ptr<gpu::ComputePipeline> lookup_;
    VkDescriptorSet lookupSet_ = VK_NULL_HANDLE;
};

}  // namespace dao

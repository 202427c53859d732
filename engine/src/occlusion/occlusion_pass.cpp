// Occlusion pass: shaders/occlusion.comp.
#include "dao/passes.h"
#include "occlusion_comp.h"

namespace dao {

OcclusionPass::OcclusionPass(gpu::Context& context, const gpu::Buffer& disks, const gpu::Buffer& nodes,
                             const gpu::Buffer& pass1, const gpu::Buffer& final, const gpu::Buffer& evaluations,
                             const gpu::Buffer& faces, const gpu::Buffer& adjacencyRanges,
                             const gpu::Buffer& adjacentFaces, const Hierarchy& hierarchy)
    : pipeline_(context, occlusion_comp_spv, sizeof(occlusion_comp_spv), 8, sizeof(shader::OcclusionPush)),
      set_(pipeline_.makeSet({&disks, &nodes, &pass1, &final, &evaluations, &faces, &adjacencyRanges, &adjacentFaces})),
      receivers_(static_cast<uint32_t>(hierarchy.leafOfVertex.size())),
      root_(hierarchy.root),
      leaves_(hierarchy.leafCount()) {}

void OcclusionPass::record(VkCommandBuffer cmd, const OcclusionSettings& s, uint32_t pass) {
    shader::OcclusionPush push{};
    push.receiverCount = receivers_;
    push.root = root_;
    push.leafCount = leaves_;
    push.kernel = static_cast<uint32_t>(s.kernel);
    push.facing = static_cast<uint32_t>(s.facing);
    push.pass = pass;
    push.passes = static_cast<uint32_t>(s.passes);
    push.brute = s.brute ? 1u : 0u;
    push.threshold = s.threshold;
    push.blend = s.blend;
    push.nearField = s.nearField;
    push.directional = s.directional ? 1u : 0u;
    pipeline_.dispatch(cmd, set_, &push, receivers_);
}

}  // namespace dao

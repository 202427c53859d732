// Occlusion pass: shaders/occlusion.comp.
#include <algorithm>
#include <string>

#include "dao/error.h"
#include "dao/passes.h"
#include "occlusion_comp.h"

namespace dao {

namespace {

// (shared.h: the bindings read through texel views)
constexpr uint32_t kTexelBindings = 1u << DAO_OCCLUSION_OWNED_RANGES | 1u << DAO_OCCLUSION_OWNED_POLYGONS |
                                    1u << DAO_OCCLUSION_NODE_TEXELS | 1u << DAO_OCCLUSION_NODE_LINK_TEXELS |
                                    1u << DAO_OCCLUSION_DISK_TEXELS;

}  // namespace

OcclusionPass::OcclusionPass(gpu::Context& context, const gpu::Buffer& disks, const gpu::Buffer& nodes,
                             const gpu::Buffer& pass1, const gpu::Buffer& final, const gpu::Buffer& evaluations,
                             const gpu::Buffer& ownedRanges, const gpu::Buffer& ownedPolygons,
                             const gpu::Buffer& frameNeighbors, const gpu::Buffer& bruteStates,
                             const gpu::Buffer& receiverLeaves, uint32_t coarseReceiverCount,
                             const gpu::Buffer& refineList, uint32_t carriedCount, const gpu::Buffer& radiance,
                             const gpu::Buffer& indirect, const gpu::Buffer& darkness, const Hierarchy& hierarchy)
    : context_(context),
      bindings_({{DAO_OCCLUSION_DISKS, &disks}, {DAO_OCCLUSION_NODES, &nodes}, {DAO_OCCLUSION_PASS1, &pass1},
                 {DAO_OCCLUSION_FINAL, &final}, {DAO_OCCLUSION_EVALUATIONS, &evaluations},
                 {DAO_OCCLUSION_OWNED_RANGES, &ownedRanges, VK_FORMAT_R32G32_UINT},
                 {DAO_OCCLUSION_OWNED_POLYGONS, &ownedPolygons, VK_FORMAT_R32G32B32A32_UINT},
                 {DAO_OCCLUSION_BRUTE_STATES, &bruteStates}, {DAO_OCCLUSION_RECEIVER_LEAVES, &receiverLeaves},
                 {DAO_OCCLUSION_REFINE_LIST, &refineList}, {DAO_OCCLUSION_RADIANCE, &radiance},
                 {DAO_OCCLUSION_INDIRECT, &indirect},
                 {DAO_OCCLUSION_NODE_TEXELS, &nodes, VK_FORMAT_R32G32B32A32_SFLOAT},
                 {DAO_OCCLUSION_NODE_LINK_TEXELS, &nodes, VK_FORMAT_R32G32B32A32_UINT},
                 {DAO_OCCLUSION_DISK_TEXELS, &disks, VK_FORMAT_R32G32B32A32_SFLOAT},
                 {DAO_OCCLUSION_FRAME_NEIGHBORS, &frameNeighbors}, {DAO_OCCLUSION_DARKNESS, &darkness}}),
      receivers_(static_cast<uint32_t>(hierarchy.leafOfVertex.size())),
      coarseReceivers_(coarseReceiverCount),
      carried_(carriedCount),
      root_(hierarchy.root),
      leaves_(hierarchy.leafCount()),
      layered_(hierarchy.layered()) {
    if (ownedPolygons.size() / sizeof(glm::uvec4) > DAO_NEAR_POLYGON_LIMIT)
        throw DeviceLimitError("the surface has more near polygons than the occlusion pass indexes (" +
                               std::to_string(DAO_NEAR_POLYGON_LIMIT) + ")");
    // a device that cannot build the pass fails here, not in the first frame
    pipeline(walkMode(Walk::Auto) | cellsMode(OcclusionSettings{}));
}

Walk resolvedWalk(const gpu::Context& context, Walk walk) {
    if (walk != Walk::Auto) return walk;
    return context.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ? Walk::Receiver : Walk::Subgroup;
}

const char* walkName(const gpu::Context& context, Walk walk) {
    return resolvedWalk(context, walk) == Walk::Receiver ? "receiver" : "subgroup";
}

gpu::ComputePipeline& OcclusionPass::pipeline(uint32_t mode) {
    if (!pipelines_[mode]) {  // (kept only once both the pipeline and its set exist)
        const std::vector<uint32_t> constants = {(mode & BruteForce) ? 1u : 0u, (mode & Gather) ? 1u : 0u,
                                                 (mode & SecondPass) ? 1u : 0u, (mode & ReceiverWalk) ? 1u : 0u,
                                                 (mode & Cells) ? 1u : 0u, (mode & Moments) ? 1u : 0u};
        auto made = std::make_unique<gpu::ComputePipeline>(context_, occlusion_comp_spv, sizeof(occlusion_comp_spv),
                                                           DAO_OCCLUSION_BINDINGS, sizeof(shader::OcclusionPush), constants,
                                                           kTexelBindings);
        sets_[mode] = made->makeSet(bindings_);
        pipelines_[mode] = std::move(made);
    }
    return *pipelines_[mode];
}

uint32_t OcclusionPass::cellsMode(const OcclusionSettings& s) const { return usesCoverageCells(s, layered_) ? Cells : 0u; }

void OcclusionPass::prepare(const OcclusionSettings& settings) {
    const uint32_t brute = (settings.brute ? BruteForce : walkMode(settings.walk)) | cellsMode(settings) | momentsMode(settings);
    if (settings.method == Method::Disks) pipeline(brute);
    if (settings.method == Method::Disks && settings.passes == 2) pipeline(brute | SecondPass);
    if (settings.indirect > 0) {
        OcclusionSettings gather = settings;
        gather.brute = false;
        pipeline(Gather | walkMode(settings.walk) | cellsMode(settings) | momentsMode(gather));
    }
}

void OcclusionPass::record(VkCommandBuffer cmd, const OcclusionSettings& settings, uint32_t pass, bool refined) {
    OcclusionSettings s = settings;
    if (pass == DAO_PASS_GATHER) {  // over the hierarchy, form factors, light from front faces
        s.kernel = Kernel::FormFactor;
        s.facing = Facing::Front;
        s.brute = false;
        s.darkThreshold = 0.0f;  // (tau everywhere, as computeIndirect gathers)
    }
    shader::OcclusionPush push{};
    push.listed = refined ? DAO_RECEIVERS_REFINED : s.coarseReceivers ? DAO_RECEIVERS_LISTED : DAO_RECEIVERS_LEAVES;
    push.receiverCount = refined ? carried_ : s.coarseReceivers ? coarseReceivers_ : receivers_;
    if (push.receiverCount == 0) return;
    push.root = root_;
    push.leafCount = leaves_;
    push.kernel = static_cast<uint32_t>(s.kernel);
    push.facing = static_cast<uint32_t>(s.facing);
    push.passes = static_cast<uint32_t>(s.passes);
    push.threshold = s.threshold;
    push.darkThreshold = s.darkThreshold;
    push.darkFrom = s.darkFrom;
    push.darkTo = s.darkTo;
    push.horizonScale = s.horizonScale;
    push.edgeScale = s.edgeScale;
    push.clusterNormals = static_cast<uint32_t>(s.clusterNormals);
    push.cellFootprint = cellFootprintFor(s, layered_);
    push.blend = s.blend;
    push.nearField = s.nearField;
    push.lodBand = s.lodBand;
    push.directional = s.directional ? 1u : 0u;
    push.horizonCull = s.horizonCull ? 1u : 0u;
    push.iterationLimit = s.iterationLimit;
    const uint32_t mode = (pass == DAO_PASS_GATHER ? Gather : (s.brute ? BruteForce : 0u) | (pass == 2 ? SecondPass : 0u)) |
                          (s.brute ? 0u : walkMode(s.walk)) | cellsMode(s) | momentsMode(s);
    gpu::ComputePipeline& chosen = pipeline(mode);
    if (!s.brute) {
        push.chunkFlags = DAO_CHUNK_FIRST | DAO_CHUNK_LAST;
        chosen.dispatch(cmd, sets_[mode], &push, push.receiverCount);
        return;
    }
    for (uint32_t begin = 0; begin < leaves_ || begin == 0; begin += DAO_BRUTE_CHUNK) {
        push.emitterBegin = begin;
        push.emitterEnd = std::min(leaves_, begin + DAO_BRUTE_CHUNK);
        push.chunkFlags = (begin == 0 ? DAO_CHUNK_FIRST : 0u) | (push.emitterEnd == leaves_ ? DAO_CHUNK_LAST : 0u);
        if (begin > 0)  // the previous chunk's partial sums
            gpu::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                               VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                               VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
        chosen.dispatch(cmd, sets_[mode], &push, push.receiverCount);
        if (push.emitterEnd == leaves_) break;
    }
}

}  // namespace dao

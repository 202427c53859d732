// The frame: skin -> refine -> disks -> refit -> occlusion 1 -> occlusion 2 -> shade (or depth maps
// instead of refit and occlusion), recorded top to bottom in recordFrame().
#include "dao/renderer.h"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <stdexcept>

#include "dao/error.h"
#include "dao/prepared_scene.h"

namespace dao {

namespace {

template <class T>
gpu::Buffer makeStorage(gpu::Context& context, const std::vector<T>& data) {
    gpu::Buffer b = gpu::storageBuffer(context, data.size() * sizeof(T));
    b.upload(data);
    return b;
}

template <class T>
std::vector<T> download(gpu::Buffer& b, size_t count) {
    std::vector<T> v(count);
    b.download(v.data(), v.size() * sizeof(T));
    return v;
}

// Cluster id of every vertex at every level, level-major, for the clusters view.
std::vector<uint32_t> clusterTable(const Hierarchy& h) {
    std::vector<uint32_t> table;
    for (uint32_t l = 0; l < h.levels.size(); ++l) {
        const std::vector<uint32_t> ids = h.clusterOfVertex(l);
        table.insert(table.end(), ids.begin(), ids.end());
    }
    return table;
}

// All passes in one command buffer, each inside a GPU timestamp scope.
class TimestampRecorder : public PassRecorder {
public:
    TimestampRecorder(VkCommandBuffer cmd, gpu::Timestamps& timestamps) : cmd_(cmd), timestamps_(timestamps) {
        timestamps_.reset(cmd_);
    }
    VkCommandBuffer begin(const char* name) override {
        timestamps_.begin(cmd_, name);
        return cmd_;
    }
    void end() override { timestamps_.end(cmd_); }

private:
    VkCommandBuffer cmd_;
    gpu::Timestamps& timestamps_;
};

// One submission per pass, timed on the host from recording to completion.
class IsolatedRecorder : public PassRecorder {
public:
    explicit IsolatedRecorder(gpu::Context& context) : context_(context) {}
    ~IsolatedRecorder() override {
        if (cmd_) vkFreeCommandBuffers(context_.device, context_.commandPool, 1, &cmd_);
        if (fence_) vkDestroyFence(context_.device, fence_, nullptr);
    }
    VkCommandBuffer begin(const char* name) override {
        if (!cmd_) {
            VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
            alloc.commandPool = context_.commandPool;
            alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
            alloc.commandBufferCount = 1;
            gpu::check(vkAllocateCommandBuffers(context_.device, &alloc, &cmd_), "vkAllocateCommandBuffers");
            VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
            gpu::check(vkCreateFence(context_.device, &fenceInfo, nullptr, &fence_), "vkCreateFence");
        }
        name_ = name;
        start_ = std::chrono::steady_clock::now();
        VkCommandBufferBeginInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        gpu::check(vkBeginCommandBuffer(cmd_, &info), "vkBeginCommandBuffer");
        return cmd_;
    }
    void end() override {
        gpu::check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
        VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cmd_;
        gpu::check(vkQueueSubmit(context_.queue, 1, &submit, fence_), "vkQueueSubmit");
        const VkResult r = vkWaitForFences(context_.device, 1, &fence_, VK_TRUE, UINT64_MAX);
        if (r == VK_ERROR_DEVICE_LOST) throw DeviceError("the Vulkan device was lost while running the frame");
        gpu::check(r, "vkWaitForFences");
        gpu::check(vkResetFences(context_.device, 1, &fence_), "vkResetFences");
        gpu::check(vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
        scopes.push_back({name_, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count()});
    }
    std::vector<gpu::Timestamps::Scope> scopes;

private:
    gpu::Context& context_;
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;
    VkFence fence_ = VK_NULL_HANDLE;
    std::string name_;
    std::chrono::steady_clock::time_point start_;
};

// The carry with its carried vertices in leaf order (the result does not depend on the order): the
// refine list it collects then keeps neighbouring receivers together.
ReceiverCarry inLeafOrder(const ReceiverCarry& c, const Hierarchy& h) {
    std::vector<uint32_t> order(c.carried.size());
    for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](uint32_t a, uint32_t b) { return h.leafOfVertex[c.carried[a]] < h.leafOfVertex[c.carried[b]]; });
    ReceiverCarry sorted = c;
    for (uint32_t i = 0; i < order.size(); ++i) {
        sorted.carried[i] = c.carried[order[i]];
        sorted.ranges[i] = c.ranges[order[i]];
    }
    return sorted;
}

// Refinement::frameNeighbors, each vertex its own where a refinement built by hand has none.
std::vector<uint32_t> frameNeighborsOf(const Refinement& r) {
    std::vector<uint32_t> out(r.vertexCount());
    for (uint32_t v = 0; v < out.size(); ++v) out[v] = frameNeighborOf(r, v);
    return out;
}

// The leaves of the coarse receivers, ascending: neighbouring invocations stay neighbours.
std::vector<uint32_t> receiverLeaves(const Hierarchy& h, const std::vector<uint32_t>& receivers) {
    std::vector<uint32_t> leaves;
    for (uint32_t v : receivers) leaves.push_back(h.leafOfVertex[v]);
    std::sort(leaves.begin(), leaves.end());
    return leaves;
}

// The vertex of each of receiverLeaves' leaves, in its order.
std::vector<uint32_t> leafVertices(const Hierarchy& h, const std::vector<uint32_t>& leaves) {
    std::vector<uint32_t> vertices;
    for (uint32_t leaf : leaves) vertices.push_back(shader::nodeVertex(h.nodes[leaf].links));
    return vertices;
}

constexpr uint32_t kBruteMaxDisks = 262144;

// Brute force keeps a BruteState per receiver between its chunks (544 bytes: room for the
// coverage cells), within the device's storage-buffer range: the scenes above get no state
// buffer, and brute force refuses them.
uint32_t bruteMaxDisks(const gpu::Context& context) {
    const VkDeviceSize range = context.properties.limits.maxStorageBufferRange / sizeof(shader::BruteState);
    return uint32_t(std::min<VkDeviceSize>(kBruteMaxDisks, range));
}
constexpr VkPipelineStageFlags2 kCompute = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
constexpr VkAccessFlags2 kWrite = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
// Shader reads of storage buffers and of texel views (sampled reads: the disks and occlusion passes).
constexpr VkAccessFlags2 kRead = VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;

}  // namespace

Renderer::Renderer(gpu::Context& context, const Cage& cage, const Refinement& refinement, const Hierarchy& hierarchy,
                   uint32_t width, uint32_t height) try
    : context_(context),
      cageCount_(static_cast<uint32_t>(cage.vertices.size())),
      refinedCount_(refinement.vertexCount()),
      paletteSize_(cage.paletteSize),
      levelCount_(static_cast<uint32_t>(hierarchy.levels.size())),
      refinementLevel_(refinement.level),
      cage_(makeStorage(context, cage.vertices)),
      palette_(gpu::storageBuffer(context, cage.paletteSize * sizeof(glm::mat4), gpu::MemoryUse::Upload)),
      skinned_(gpu::storageBuffer(context, cageCount_ * sizeof(glm::vec4))),
      influenceRanges_(makeStorage(context, cage.influenceRanges)),
      influences_(makeStorage(context, cage.influences)),
      morphRanges_(makeStorage(context, cage.morphRanges)),
      morphDeltas_(makeStorage(context, cage.morphDeltas)),
      morphWeights_(gpu::storageBuffer(context, std::max<uint32_t>(cage.morphTargetCount, 1) * sizeof(float), gpu::MemoryUse::Upload)),
      morphTargetCount_(cage.morphTargetCount),
      stencilRanges_(makeStorage(context, refinement.stencilRanges)),
      stencilSources_(makeStorage(context, refinement.stencilSources)),
      stencilWeights_(makeStorage(context, refinement.stencilWeights)),
      refined_(gpu::storageBuffer(context, refinedCount_ * sizeof(glm::vec4))),
      faces_(makeStorage(context, refinement.faces)),
      adjacencyRanges_(makeStorage(context, refinement.adjacencyRanges)),
      adjacentFaces_(makeStorage(context, refinement.adjacentFaces)),
      ownedRanges_(makeStorage(context, refinement.ownedRanges)),
      ownedPolygons_(makeStorage(context, refinement.ownedPolygons)),
      frameNeighbors_(makeStorage(context, frameNeighborsOf(refinement))),
      disks_(gpu::storageBuffer(context, refinedCount_ * sizeof(shader::Disk))),
      nodes_(makeStorage(context, hierarchy.nodes)),
      pass1_(gpu::storageBuffer(context, refinedCount_ * sizeof(shader::Occlusion))),
      final_(gpu::storageBuffer(context, refinedCount_ * sizeof(shader::Occlusion))),
      evaluations_(makeStorage(context, std::vector<uint32_t>(refinedCount_, 0))),
      bruteStates_(gpu::storageBuffer(
          context, refinedCount_ <= bruteMaxDisks(context) ? refinedCount_ * sizeof(shader::BruteState) : 16)),
      coarseReceivers_(refinement.carry.receivers),
      receiverLeaves_(makeStorage(context, receiverLeaves(hierarchy, refinement.carry.receivers))),
      receiverVertices_(makeStorage(context, leafVertices(hierarchy, receiverLeaves(hierarchy, refinement.carry.receivers)))),
      orderedLeaves_(makeStorage(context, receiverLeaves(hierarchy, refinement.carry.receivers))),
      carried_(makeStorage(context, inLeafOrder(refinement.carry, hierarchy).carried)),
      carryRanges_(makeStorage(context, inLeafOrder(refinement.carry, hierarchy).ranges)),
      carrySources_(makeStorage(context, refinement.carry.sources)),
      carryWeights_(makeStorage(context, refinement.carry.weights)),
      refineList_(gpu::storageBuffer(context, (1 + 2 * refinement.carry.carried.size()) * sizeof(uint32_t))),
      refineKeys_(gpu::storageBuffer(context, refinement.carry.carried.size() * sizeof(uint32_t))),
      surfacePoints_(makeStorage(context, refinement.surfacePoints)),
      surfaceTriangles_(makeStorage(context, refinement.surfaceTriangles)),
      clusters_(makeStorage(context, clusterTable(hierarchy))),
      albedo_(makeStorage(context, vertexAlbedo(cage, refinement))),
      radiance_(gpu::storageBuffer(context, hierarchy.nodes.size() * sizeof(glm::vec4))),
      indirect_(makeStorage(context, std::vector<glm::vec4>(refinedCount_, glm::vec4(0.0f)))),
      darkness_(makeStorage(context, std::vector<float>(refinedCount_, 0.0f))),
      target_(context, width, height),
      timestamps_(context, 12) {  // at most 10 scopes: skin .. occlusion2, indirect1, indirect2, shade
    if (hierarchy.leafOfVertex.size() != refinedCount_)
        throw InputError("the disk hierarchy was built for another refinement");
    skin_ = std::make_unique<SkinPass>(context, cage_, palette_, skinned_, morphRanges_, morphDeltas_, morphWeights_,
                                       influenceRanges_, influences_, cageCount_);
    refine_ = std::make_unique<StencilPass>(context, skinned_, stencilRanges_, stencilSources_, stencilWeights_,
                                            refined_, refinedCount_);
    disksPass_ = std::make_unique<DisksPass>(context, refined_, faces_, adjacencyRanges_, adjacentFaces_,
                                             ownedRanges_, ownedPolygons_, disks_, refinedCount_);
    refit_ = std::make_unique<RefitPass>(context, disks_, pass1_, nodes_, albedo_, final_, indirect_, radiance_,
                                         hierarchy.levels);
    occlusion_ = std::make_unique<OcclusionPass>(context, disks_, nodes_, pass1_, final_, evaluations_,
                                                 ownedRanges_, ownedPolygons_, frameNeighbors_, bruteStates_, orderedLeaves_,
                                                 static_cast<uint32_t>(coarseReceivers_.size()), refineList_,
                                                 static_cast<uint32_t>(refinement.carry.carried.size()), radiance_,
                                                 indirect_, darkness_, hierarchy);
    carry_ = std::make_unique<CarryPass>(context, pass1_, final_, indirect_, carried_, carryRanges_, carrySources_, carryWeights_,
                                         refineList_, evaluations_, refineKeys_, static_cast<uint32_t>(refinement.carry.carried.size()));
    order_ = std::make_unique<OrderPass>(context, receiverLeaves_, receiverVertices_, evaluations_, orderedLeaves_, refineList_,
                                         refineKeys_, static_cast<uint32_t>(coarseReceivers_.size()),
                                         static_cast<uint32_t>(refinement.carry.carried.size()));
    textures_ = std::make_unique<BaseColorTextures>(context, cage.images, cage.textures);
    shade_ = std::make_unique<ShadePass>(context, surfacePoints_, refined_, disks_, final_, clusters_, indirect_,
                                         surfaceTriangles_,
                                         refinement.draws, *textures_);
    triangles_ = refinement.triangles;
} catch (const DeviceLimitError& e) {
    // The members built so far are already destroyed; say what was too large and what helps.
    throw DeviceLimitError("the scene (" + std::to_string(refinement.vertexCount()) + " refined vertices, " +
                      std::to_string(hierarchy.nodes.size()) + " disk nodes) does not fit " + context.deviceName() +
                      "; a lower subdivision level does: " + e.what());
}

Renderer::Renderer(gpu::Context& context, const PreparedScene& scene, uint32_t width, uint32_t height)
    : Renderer(context, scene.cage, scene.refinement, scene.hierarchy, width, height) {
    darknessPoses_ = scene.darknessPoses();
}

void Renderer::calibrateDarkness(const std::vector<FrameInputs>& poses, Timing timing) {
    if (poses.empty()) throw std::invalid_argument("calibrateDarkness: no poses");
    const auto started = std::chrono::steady_clock::now();
    std::vector<float> largest(refinedCount_, 0.0f);
    for (const FrameInputs& pose : poses) {
        FrameInputs in;
        in.palette = pose.palette;
        in.morphWeights = pose.morphWeights;
        in.camera = pose.camera;
        in.occlusion = darknessSettings(!coarseReceivers_.empty());
        render(in, timing);
        checkWalksComplete();  // (a walk cut short would read too light)
        const std::vector<shader::Occlusion> result = pass1();
        for (uint32_t v = 0; v < refinedCount_; ++v)
            largest[v] = std::max(largest[v], 1.0f - result[v].bentAccessibility.w);
    }
    darkness_.upload(largest);
    darknessCalibrated_ = true;
    darknessMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
}

std::vector<float> Renderer::darkness() { return download<float>(darkness_, refinedCount_); }

Renderer::~Renderer() = default;

void Renderer::recordFrame(PassRecorder& recorder, const FrameInputs& in, bool shadeOnly) {
    // Each pass's closing timestamp comes after the barrier that waits for the pass: on a GPU the
    // barrier costs nothing extra, and it keeps a pass's work inside its own scope.
    // The palette was written by the host before submission; vkQueueSubmit orders host writes.
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    if (!shadeOnly) {  // (FrameInputs::reuseOcclusion: the last frame's results stand)
        cmd = recorder.begin("skin");
        skin_->record(cmd);
        gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead);
        recorder.end();

        cmd = recorder.begin("refine");
        refine_->record(cmd);
        gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead);
        recorder.end();

        cmd = recorder.begin("disks");
        disksPass_->record(cmd);
        gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead);
        recorder.end();

        if (in.occlusion.method == Method::DepthMaps) {
            cmd = recorder.begin("depthmaps");
            depthMaps_->record(cmd);
            gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute | VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, kRead | kWrite);
            recorder.end();
        } else {
            recordDiskOcclusion(recorder, in);
        }
        if (in.occlusion.indirect > 0) recordIndirect(recorder, in);
    }

    cmd = recorder.begin("shade");
    target_.beginRendering(cmd, glm::vec4(0.92f, 0.93f, 0.95f, 1.0f));
    shader::ShadePush push{};
    push.viewProjection = in.camera.viewProjection();
    push.cameraPosition = glm::vec4(in.camera.position, 1.0f);
    push.lightDirection = glm::vec4(shader::keyLightDirection(), 0.0f);
    push.indirect = in.occlusion.indirect > 0 ? 1u : 0u;
    push.mode = in.mode;
    push.clusterLevel = std::min(in.clusterLevel, levelCount_ - 1);
    push.vertexCount = refinedCount_;
    shade_->record(cmd, push, in.textures);
    target_.endRenderingAndCopy(cmd);
    // Later readbacks of the compute results copy these buffers or, when they are mapped, read them
    // directly: make the writes visible to transfers and to the host.
    gpu::memoryBarrier(cmd, kCompute, kWrite, VK_PIPELINE_STAGE_2_COPY_BIT | VK_PIPELINE_STAGE_2_HOST_BIT,
                       VK_ACCESS_2_TRANSFER_READ_BIT | VK_ACCESS_2_HOST_READ_BIT);
    recorder.end();
}

void Renderer::recordDiskOcclusion(PassRecorder& recorder, const FrameInputs& in) {
    VkCommandBuffer cmd = recorder.begin("refit");
    refit_->record(cmd, 0);
    gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead);
    recorder.end();

    // Coarse receivers: each pass's result is carried to the other vertices, and the vertices where
    // the carry is unreliable (listed by pass 1's carry) are computed directly.
    const bool carry = in.occlusion.coarseReceivers;
    const bool onePass = in.occlusion.passes == 1;
    const VkPipelineStageFlags2 kComputeOrVertex = kCompute | VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT;
    // The receiver walk takes the coarse receivers in the order of their last walks' lengths, and
    // the refine list in the order of its parents' walks (OrderPass).
    const bool ordered = carry && resolvedWalk(context_, in.occlusion.walk) == Walk::Receiver;
    cmd = recorder.begin("occlusion1");
    if (carry) {
        vkCmdFillBuffer(cmd, refineList_.handle(), 0, sizeof(uint32_t), 0);  // the refine list's count
        gpu::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, kCompute, kRead | kWrite);
        order_->record(cmd, ordered);  // (reads the last frame's counts, which the walk overwrites)
        gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead | kWrite);
    }
    occlusion_->record(cmd, in.occlusion, 1);
    gpu::memoryBarrier(cmd, kCompute, kWrite, kComputeOrVertex, kRead | kWrite);
    if (carry) {
        carry_->record(cmd, CarryPass::Target::Pass1, true, carryTolerance(in.occlusion, refinementLevel_, coarseReceivers_.size()));
        if (onePass) carry_->record(cmd, CarryPass::Target::Final);  // one pass: its result is also the final one
        gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead | kWrite);
        if (ordered) {  // the refine list too, by its parents' walks
            order_->recordRefineList(cmd);
            gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead | kWrite);
        }
        occlusion_->record(cmd, in.occlusion, 1, true);
        gpu::memoryBarrier(cmd, kCompute, kWrite, kComputeOrVertex, kRead | kWrite);
    }
    recorder.end();

    if (!onePass) {
        // Pass 2 needs each emitter's own pass-1 accessibility: refit it up the hierarchy first.
        cmd = recorder.begin("occlusion2");
        refit_->record(cmd, 1);
        gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead);
        occlusion_->record(cmd, in.occlusion, 2);
        gpu::memoryBarrier(cmd, kCompute, kWrite, kComputeOrVertex, kRead | kWrite);
        if (carry) {
            carry_->record(cmd, CarryPass::Target::Final);
            gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead | kWrite);
            occlusion_->record(cmd, in.occlusion, 2, true);
            gpu::memoryBarrier(cmd, kCompute, kWrite, kComputeOrVertex, kRead | kWrite);
        }
        recorder.end();
    }
}

void Renderer::recordIndirect(PassRecorder& recorder, const FrameInputs& in) {
    // Coarse receivers gather like they occlude, with the carry and pass 1's refine list; depth
    // maps made neither, so their gather is at every vertex.
    OcclusionSettings gatherSettings = in.occlusion;
    gatherSettings.coarseReceivers = in.occlusion.coarseReceivers && in.occlusion.method == Method::Disks;
    for (uint32_t bounce = 1; bounce <= in.occlusion.indirect; ++bounce) {
        VkCommandBuffer cmd = recorder.begin(bounce == 1 ? "indirect1" : "indirect2");
        if (bounce == 1 && in.occlusion.method == Method::DepthMaps) {
            // The depth maps neither refitted the nodes nor reset the walks' counts (a gather cut
            // short flags them).
            vkCmdFillBuffer(cmd, evaluations_.handle(), 0, VK_WHOLE_SIZE, 0);
            refit_->record(cmd, 0);
            gpu::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT | kCompute,
                               VK_ACCESS_2_TRANSFER_WRITE_BIT | kWrite, kCompute, kRead | kWrite);
        }
        // What each disk reflects (from the final results and, for bounce 2, the indirect light
        // gathered by bounce 1), refitted up the hierarchy; then the gather over it.
        refit_->record(cmd, DAO_REFIT_RADIANCE_MODE, bounce);
        gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead | kWrite);
        occlusion_->record(cmd, gatherSettings, DAO_PASS_GATHER);
        gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute | VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, kRead | kWrite);
        if (gatherSettings.coarseReceivers) {
            // As for the occlusion: carried to the other vertices, and computed directly where
            // pass 1's carry listed them.
            carry_->record(cmd, CarryPass::Target::Indirect);
            gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead | kWrite);
            occlusion_->record(cmd, gatherSettings, DAO_PASS_GATHER, true);
            gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute | VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, kRead | kWrite);
        }
        recorder.end();
    }
}

void Renderer::render(const FrameInputs& in, Timing timing) {
    if (in.palette.size() != paletteSize_) throw InputError("the joint palette does not match the scene");
    if (in.occlusion.indirect > 2)
        throw InputError("indirect light has 0, 1 or 2 bounces (not " + std::to_string(in.occlusion.indirect) + ")");
    if (in.occlusion.passes != 1 && in.occlusion.passes != 2) throw InputError("occlusion passes must be 1 or 2 (not " + std::to_string(in.occlusion.passes) + ")");
    if (in.occlusion.coarseTolerance != kCoarseToleranceAuto && !(in.occlusion.coarseTolerance >= 0.0f && std::isfinite(in.occlusion.coarseTolerance)))
        throw InputError("the coarse tolerance must be auto or a finite number >= 0");
    if (in.occlusion.brute && refinedCount_ > bruteMaxDisks(context_))
        throw InputError("brute force is limited to " + std::to_string(bruteMaxDisks(context_)) +
                         " disks on this device (this scene has " + std::to_string(refinedCount_) +
                         "): it is the O(n^2) baseline");
    if (!(in.occlusion.darkThreshold >= 0.0f && in.occlusion.darkThreshold < 1e6f))
        throw InputError("the dark threshold must be 0 (off) or a number > 0 below 1e6");
    if (!(in.occlusion.darkFrom >= 0.0f && in.occlusion.darkTo <= 1.0f && in.occlusion.darkFrom <= in.occlusion.darkTo))
        throw InputError("the dark threshold's ramp must lie in [0, 1], from <= to");
    if (!(in.occlusion.cellFootprint == kCellFootprintAuto || (in.occlusion.cellFootprint >= 0.0f && in.occlusion.cellFootprint <= 2.0f)))
        throw InputError("the cells' least footprint must be auto or lie in [0, 2]");
    if (in.morphWeights.size() != morphTargetCount_)
        throw InputError("the morph weights do not match the scene (" + std::to_string(in.morphWeights.size()) + " for " +
                         std::to_string(morphTargetCount_) + " targets)");
    if (in.occlusion.method == Method::Disks && !in.occlusion.brute && in.occlusion.darkThreshold > 0.0f && !darknessCalibrated_) {
        if (darknessPoses_.empty())
            throw std::logic_error("Renderer: a dark threshold needs calibrateDarkness first (a renderer made from parts has no clip to take it over)");
        calibrateDarkness(darknessPoses_, timing);
    }
    palette_.upload(in.palette.data(), in.palette.size() * sizeof(glm::mat4));
    const bool shadeOnly = in.reuseOcclusion && occlusionValid_ && in.palette == lastPalette_ &&
                           in.morphWeights == lastMorphWeights_ && in.occlusion == lastOcclusion_ &&
                           in.boundingSphere == lastBoundingSphere_;
    if (shadeOnly) {
        record(in, timing, true);
        return;
    }
    occlusionValid_ = false;  // (until this frame has computed them)
    if (morphTargetCount_ > 0) morphWeights_.upload(in.morphWeights.data(), in.morphWeights.size() * sizeof(float));
    lastCoarse_ = in.occlusion.coarseReceivers && in.occlusion.method == Method::Disks;
    lastIndirect_ = in.occlusion.indirect > 0;
    if (in.occlusion.method == Method::DepthMaps) {
        if (!depthMaps_ || depthMaps_->resolution() != in.occlusion.depthMapResolution) {
            depthMaps_.reset();
            depthMaps_ = std::make_unique<DepthMapPass>(context_, refined_, triangles_, disks_, final_, refinedCount_,
                                                        in.occlusion.depthMapResolution);
        }
        depthMaps_->prepare(in.occlusion.directions, in.boundingSphere);
    }
    occlusion_->prepare(in.occlusion);  // (shader compiles before any timed pass)
    shade_->prepare(in.occlusion.indirect > 0);
    record(in, timing, false);
    occlusionValid_ = true;
    lastPalette_ = in.palette;
    lastMorphWeights_ = in.morphWeights;
    lastOcclusion_ = in.occlusion;
    lastBoundingSphere_ = in.boundingSphere;
}

void Renderer::record(const FrameInputs& in, Timing timing, bool shadeOnly) {
    if (timing == Timing::Isolated) {
        IsolatedRecorder recorder(context_);
        recordFrame(recorder, in, shadeOnly);
        passTimes_ = recorder.scopes;
        return;
    }
    context_.submitAndWait([&](VkCommandBuffer cmd) {
        TimestampRecorder recorder(cmd, timestamps_);
        recordFrame(recorder, in, shadeOnly);
    });
    passTimes_ = timestamps_.read();
}

std::vector<glm::vec4> Renderer::skinnedCage() { return download<glm::vec4>(skinned_, cageCount_); }
std::vector<glm::vec4> Renderer::refinedPositions() { return download<glm::vec4>(refined_, refinedCount_); }
std::vector<shader::Disk> Renderer::disks() { return download<shader::Disk>(disks_, refinedCount_); }
std::vector<shader::DiskNode> Renderer::nodes() { return download<shader::DiskNode>(nodes_, nodes_.size() / sizeof(shader::DiskNode)); }
std::vector<shader::Occlusion> Renderer::pass1() { return download<shader::Occlusion>(pass1_, refinedCount_); }
std::vector<shader::Occlusion> Renderer::occlusion() { return download<shader::Occlusion>(final_, refinedCount_); }
std::vector<glm::vec4> Renderer::indirect() {
    if (!lastIndirect_) return std::vector<glm::vec4>(refinedCount_, glm::vec4(0.0f));
    return download<glm::vec4>(indirect_, refinedCount_);
}
std::vector<uint32_t> Renderer::receiverCounts(bool withRefined) {
    std::vector<uint32_t> v = download<uint32_t>(evaluations_, refinedCount_);
    if (!lastCoarse_) return v;
    std::vector<uint32_t> coarse;
    for (uint32_t r : coarseReceivers_) coarse.push_back(v[r]);
    if (withRefined) {  // the carried vertices the last frame computed directly
        const std::vector<uint32_t> list = download<uint32_t>(refineList_, refineList_.size() / sizeof(uint32_t));
        for (uint32_t i = 0; i < list[0] && 2 * i + 1 < list.size(); ++i) coarse.push_back(v[list[1 + 2 * i]]);
    }
    return coarse;
}

std::vector<uint32_t> Renderer::evaluations() {
    std::vector<uint32_t> v = receiverCounts(false);
    for (uint32_t& e : v) e &= ~DAO_WALK_CUT_SHORT;
    return v;
}

std::vector<uint32_t> Renderer::orderedReceivers() {
    return download<uint32_t>(orderedLeaves_, coarseReceivers_.size());
}

std::vector<uint32_t> Renderer::refinedEvaluations() {
    if (!lastCoarse_) return {};
    std::vector<uint32_t> v = receiverCounts(true);
    v.erase(v.begin(), v.begin() + std::ptrdiff_t(coarseReceivers_.size()));
    for (uint32_t& e : v) e &= ~DAO_WALK_CUT_SHORT;
    return v;
}

void Renderer::checkWalksComplete() {
    const std::vector<uint32_t> v = receiverCounts(true);
    const size_t cut = size_t(std::count_if(v.begin(), v.end(), [](uint32_t e) { return (e & DAO_WALK_CUT_SHORT) != 0; }));
    if (cut > 0)
        throw WalkCutShortError(context_.deviceName() + " ended the occlusion walk of " + std::to_string(cut) + " of " +
                          std::to_string(v.size()) +
                          " receivers early (a walk stops at its iteration limit, and lavapipe stops any shader after "
                          "65535 loop iterations); use the hierarchy rather than brute force, or fewer disks, on this "
                          "device");
}

}  // namespace dao

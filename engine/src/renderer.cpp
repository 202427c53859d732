// The frame: skin -> refine -> disks -> shade, recorded top to bottom in recordFrame().
#include "dao/renderer.h"

#include <cstring>

namespace dao {

namespace {

template <class T>
gpu::Buffer makeStorage(gpu::Context& context, const std::vector<T>& data) {
    gpu::Buffer b = gpu::storageBuffer(context, data.size() * sizeof(T));
    b.upload(data);
    return b;
}

constexpr VkPipelineStageFlags2 kCompute = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
constexpr VkAccessFlags2 kWrite = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
constexpr VkAccessFlags2 kRead = VK_ACCESS_2_SHADER_STORAGE_READ_BIT;

}  // namespace

Renderer::Renderer(gpu::Context& context, const Cage& cage, const Refinement& refinement, uint32_t width,
                   uint32_t height)
    : context_(context),
      cageCount_(static_cast<uint32_t>(cage.vertices.size())),
      refinedCount_(refinement.vertexCount()),
      paletteSize_(cage.paletteSize),
      indexCount_(static_cast<uint32_t>(refinement.triangles.size())),
      cage_(makeStorage(context, cage.vertices)),
      palette_(gpu::storageBuffer(context, cage.paletteSize * sizeof(glm::mat4), gpu::MemoryUse::Upload)),
      skinned_(gpu::storageBuffer(context, cageCount_ * sizeof(glm::vec4))),
      stencilRanges_(makeStorage(context, refinement.stencilRanges)),
      stencilSources_(makeStorage(context, refinement.stencilSources)),
      stencilWeights_(makeStorage(context, refinement.stencilWeights)),
      refined_(gpu::storageBuffer(context, refinedCount_ * sizeof(glm::vec4))),
      faces_(makeStorage(context, refinement.faces)),
      adjacencyRanges_(makeStorage(context, refinement.adjacencyRanges)),
      adjacentFaces_(makeStorage(context, refinement.adjacentFaces)),
      disks_(gpu::storageBuffer(context, refinedCount_ * sizeof(shader::Disk))),
      colors_(makeStorage(context, refinement.colors)),
      triangles_(makeStorage(context, refinement.triangles)),
      target_(context, width, height),
      timestamps_(context, 8) {
    skin_ = std::make_unique<SkinPass>(context, cage_, palette_, skinned_, cageCount_);
    refine_ = std::make_unique<StencilPass>(context, skinned_, stencilRanges_, stencilSources_, stencilWeights_,
                                            refined_, refinedCount_);
    disksPass_ = std::make_unique<DisksPass>(context, refined_, faces_, adjacencyRanges_, adjacentFaces_, disks_,
                                             refinedCount_);
    shade_ = std::make_unique<ShadePass>(context, refined_, disks_, colors_, triangles_, indexCount_);
}

Renderer::~Renderer() = default;

void Renderer::recordFrame(VkCommandBuffer cmd, const FrameInputs& in) {
    timestamps_.reset(cmd);
    // Each pass's closing timestamp comes after the barrier that waits for the pass. On a GPU the
    // barrier costs nothing extra; on lavapipe compute runs asynchronously and only the barrier
    // waits for it, so a timestamp before the barrier would charge the work to the next pass.

    // Palette written by the host before submission; the submission itself orders host writes.
    timestamps_.begin(cmd, "skin");
    skin_->record(cmd);
    gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead);
    timestamps_.end(cmd);

    timestamps_.begin(cmd, "refine");
    refine_->record(cmd);
    gpu::memoryBarrier(cmd, kCompute, kWrite, kCompute, kRead);
    timestamps_.end(cmd);

    timestamps_.begin(cmd, "disks");
    disksPass_->record(cmd);
    gpu::memoryBarrier(cmd, kCompute, kWrite, VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, kRead);
    timestamps_.end(cmd);

    timestamps_.begin(cmd, "shade");
    target_.beginRendering(cmd, glm::vec4(0.92f, 0.93f, 0.95f, 1.0f));
    shader::ShadePush push{};
    push.viewProjection = in.camera.viewProjection();
    push.cameraPosition = glm::vec4(in.camera.position, 1.0f);
    push.lightDirection = glm::vec4(glm::normalize(glm::vec3(0.4f, 1.0f, 0.6f)), 0.0f);
    push.mode = in.mode;
    shade_->record(cmd, push);
    target_.endRenderingAndCopy(cmd);
    timestamps_.end(cmd);

    // Later readbacks of the compute results (skinnedCage(), refinedPositions(), disks()) copy
    // these buffers; make the compute writes visible to transfers.
    gpu::memoryBarrier(cmd, kCompute, kWrite, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
}

void Renderer::render(const FrameInputs& in) {
    palette_.upload(in.palette.data(), std::min<size_t>(in.palette.size(), paletteSize_) * sizeof(glm::mat4));
    context_.submitAndWait([&](VkCommandBuffer cmd) { recordFrame(cmd, in); });
}

std::vector<glm::vec4> Renderer::skinnedCage() {
    std::vector<glm::vec4> v(cageCount_);
    skinned_.download(v.data(), v.size() * sizeof(glm::vec4));
    return v;
}

std::vector<glm::vec4> Renderer::refinedPositions() {
    std::vector<glm::vec4> v(refinedCount_);
    refined_.download(v.data(), v.size() * sizeof(glm::vec4));
    return v;
}

std::vector<shader::Disk> Renderer::disks() {
    std::vector<shader::Disk> v(refinedCount_);
    disks_.download(v.data(), v.size() * sizeof(shader::Disk));
    return v;
}

}  // namespace dao

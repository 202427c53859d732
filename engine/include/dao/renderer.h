// dao: the per-frame pipeline. Owns the scene's GPU buffers and every pass; render() records one
// frame top to bottom (skin, refine, disks, refit, occlusion 1 and 2, shade), submits it and waits.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "dao/geometry.h"
#include "dao/gpu.h"
#include "dao/occlusion.h"
#include "dao/passes.h"
#include "dao/render.h"

namespace dao {

struct FrameInputs {
    std::vector<glm::mat4> palette;  ///< scenePalette() at the frame's time
    Camera camera;
    uint32_t mode = DAO_MODE_SHADED;
    OcclusionSettings occlusion;
    uint32_t clusterLevel = 2;  ///< DAO_MODE_CLUSTERS: colour by the ancestor at this level
};

class Renderer {
public:
    /// Uploads the static data (cage, stencils, faces, adjacency, hierarchy) and builds every pass.
    /// Throws DeviceError when a buffer does not fit the device's limits.
    Renderer(gpu::Context& context, const Cage& cage, const Refinement& refinement, const Hierarchy& hierarchy,
             uint32_t width, uint32_t height);
    ~Renderer();

    /// Runs one whole frame on the GPU and waits for it.
    void render(const FrameInputs& inputs);

    /// Per-pass GPU times of the last frame, in recording order.
    std::vector<gpu::Timestamps::Scope> passTimes() { return timestamps_.read(); }
    /// RGBA8 image of the last frame.
    std::vector<uint8_t> pixels() { return target_.pixels(); }
    /// Read back the last frame's skinned cage, refined positions and disks.
    std::vector<glm::vec4> skinnedCage();
    std::vector<glm::vec4> refinedPositions();
    std::vector<shader::Disk> disks();
    std::vector<shader::DiskNode> nodes();
    std::vector<shader::Occlusion> pass1();
    std::vector<shader::Occlusion> occlusion();  ///< final result of the last frame
    std::vector<uint32_t> evaluations();          ///< emitters evaluated per receiver in the last pass

    uint32_t cageVertexCount() const { return cageCount_; }
    uint32_t refinedVertexCount() const { return refinedCount_; }

private:
    void recordFrame(VkCommandBuffer cmd, const FrameInputs& inputs);

    gpu::Context& context_;
    uint32_t cageCount_, refinedCount_, paletteSize_, indexCount_, levelCount_;
    gpu::Buffer cage_, palette_, skinned_;
    gpu::Buffer stencilRanges_, stencilSources_, stencilWeights_, refined_;
    gpu::Buffer faces_, adjacencyRanges_, adjacentFaces_, disks_;
    gpu::Buffer nodes_, pass1_, final_, evaluations_;
    gpu::Buffer colors_, triangles_, clusters_;
    OffscreenTarget target_;
    gpu::Timestamps timestamps_;
    std::unique_ptr<SkinPass> skin_;
    std::unique_ptr<StencilPass> refine_;
    std::unique_ptr<DisksPass> disksPass_;
    std::unique_ptr<RefitPass> refit_;
    std::unique_ptr<OcclusionPass> occlusion_;
    std::unique_ptr<ShadePass> shade_;
};

}  // namespace dao

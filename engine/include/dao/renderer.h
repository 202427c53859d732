// dao: the per-frame pipeline. Owns the scene's GPU buffers and every pass; render() records one
// frame top to bottom (skin, refine, disks, refit, occlusion 1 and 2, shade; or depth maps instead of
// refit and occlusion), submits it and waits.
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

/// How render() times the passes. GpuTimestamps: one submission with a timestamp scope per pass
/// (the normal way). Isolated: one submission per pass, each timed on the host from the start of
/// its recording to its completion; slower, but right on drivers whose timestamps do not cover compute work (lavapipe
/// 22.3 runs compute dispatches outside its timestamp queries: docs/PERFORMANCE.md).
enum class Timing { GpuTimestamps, Isolated };

/// Where recordFrame() puts each pass: begin() returns the command buffer to record into.
class PassRecorder {
public:
    virtual ~PassRecorder() = default;
    virtual VkCommandBuffer begin(const char* name) = 0;
    virtual void end() = 0;
};

struct FrameInputs {
    std::vector<glm::mat4> palette;  ///< scenePalette() at the frame's time
    std::vector<float> morphWeights; ///< sceneMorphWeights() at the frame's time (one per morph target of the cage)
    Camera camera;
    uint32_t mode = DAO_MODE_SHADED;
    OcclusionSettings occlusion;
    uint32_t clusterLevel = 2;  ///< DAO_MODE_CLUSTERS: colour by the ancestor at this level
    bool textures = true;       ///< draw the base colour textures (else factor x COLOR_0 only)
    /// A sphere around the posed surface (xyz centre, w radius): what Method::DepthMaps frames in
    /// its maps. PreparedScene::frameAt sets it; it must be valid with depth maps.
    glm::vec4 boundingSphere{0.0f};
    /// Keep the last frame's occlusion when nothing it depends on changed: with the same palette,
    /// morph weights, occlusion settings and bounding sphere as the last frame, which computed
    /// them, only the shade pass runs, and every result is exactly the last frame's. The viewer
    /// sets it, so a paused or orbited model redraws at the speed of the raster pass; the timing
    /// tools leave it off, so every frame they time does the whole work.
    bool reuseOcclusion = false;
};

struct PreparedScene;

class Renderer {
public:
    /// Uploads the static data (cage, stencils, faces, adjacency, hierarchy) and builds every pass.
    /// Throws DeviceError when a buffer does not fit the device's limits.
    Renderer(gpu::Context& context, const Cage& cage, const Refinement& refinement, const Hierarchy& hierarchy,
             uint32_t width, uint32_t height);
    /// The same for a prepared scene (the one way the tools and tests set scenes up).
    Renderer(gpu::Context& context, const PreparedScene& scene, uint32_t width, uint32_t height);
    ~Renderer();

    /// Runs one whole frame on the GPU and waits for it. Throws InputError for settings or inputs
    /// out of range (a palette or morph weights that do not match the scene, a bad dark threshold),
    /// and std::logic_error for a dark threshold on a renderer made from parts that was given no
    /// poses (calibrateDarkness). The first frame with a dark threshold first takes the darkness.
    void render(const FrameInputs& inputs, Timing timing = Timing::GpuTimestamps);

    /// Per-pass times of the last frame in milliseconds, in recording order.
    const std::vector<gpu::Timestamps::Scope>& passTimes() const { return passTimes_; }
    /// RGBA8 image of the last frame.
    std::vector<uint8_t> pixels() { return target_.pixels(); }
    const OffscreenTarget& target() const { return target_; }
    /// Read back the last frame's skinned cage, refined positions and disks.
    std::vector<glm::vec4> skinnedCage();
    std::vector<glm::vec4> refinedPositions();
    std::vector<shader::Disk> disks();
    std::vector<shader::DiskNode> nodes();
    std::vector<shader::Occlusion> pass1();
    std::vector<shader::Occlusion> occlusion();  ///< final result of the last frame
    /// The indirect irradiance (rgb; w unused) the last frame gathered at every refined vertex:
    /// its last bounce; zero when it had none (OcclusionSettings::indirect).
    std::vector<glm::vec4> indirect();
    /// Emitters evaluated by each receiver in the last pass, in ascending vertex order (every
    /// refined vertex, or only the coarse receivers when the last frame used coarseReceivers).
    std::vector<uint32_t> evaluations();
    /// Emitters evaluated by each carried vertex the last frame computed directly (coarse
    /// receivers' refine list, in list order; empty with fine receivers).
    std::vector<uint32_t> refinedEvaluations();
    /// The coarse receivers' leaves in the order the last frame's walks took them (OrderPass: for
    /// the receiver walk sorted within each block of DAO_GROUP_SIZE by the frame before's counts).
    std::vector<uint32_t> orderedReceivers();
    /// Throws DeviceError when the device cut an occlusion walk short in the last frame (lavapipe
    /// ends a shader invocation after 65535 loop iterations: brute force over ~15k disks).
    void checkWalksComplete();

    /// The clip's darkness that OcclusionSettings::darkThreshold reads: renders each pose (its
    /// palette, morph weights and camera; everything else from darknessSettings) and keeps, per
    /// refined vertex, the largest 1 - pass-1 accessibility over them, for every later frame. A
    /// renderer made from a PreparedScene does this by itself before its first frame with a
    /// darkThreshold, over PreparedScene::darknessPoses(); one made from parts must call it first
    /// (render throws std::logic_error otherwise). Leaves the last pose's results as the last
    /// frame's. Throws std::invalid_argument for no poses.
    void calibrateDarkness(const std::vector<FrameInputs>& poses, Timing timing = Timing::GpuTimestamps);
    bool darknessCalibrated() const { return darknessCalibrated_; }
    /// The calibrated darkness per refined vertex (zero before calibrateDarkness).
    std::vector<float> darkness();
    /// Host time of the last calibrateDarkness, in milliseconds (0 before).
    double darknessMs() const { return darknessMs_; }

    uint32_t cageVertexCount() const { return cageCount_; }
    uint32_t refinedVertexCount() const { return refinedCount_; }

private:
    /// The whole frame, or (shadeOnly) only the shade pass over the last frame's results.
    void recordFrame(PassRecorder& recorder, const FrameInputs& inputs, bool shadeOnly);
    /// Records and runs recordFrame with the given timing, and keeps its pass times.
    void record(const FrameInputs& inputs, Timing timing, bool shadeOnly);
    /// The disks' part of the frame: refit, occlusion 1 (and 2), with the carry for coarse receivers.
    void recordDiskOcclusion(PassRecorder& recorder, const FrameInputs& inputs);
    /// The indirect light's bounces: per bounce the reflected light refitted, then the gather.
    void recordIndirect(PassRecorder& recorder, const FrameInputs& inputs);
    /// The last frame's receivers' evaluation words (with coarse receivers: and, withRefined, those
    /// of the carried vertices it computed directly).
    std::vector<uint32_t> receiverCounts(bool withRefined);
    std::vector<gpu::Timestamps::Scope> passTimes_;

    gpu::Context& context_;
    uint32_t cageCount_, refinedCount_, paletteSize_, levelCount_;
    int refinementLevel_;  // the carry's default tolerance depends on it (carryTolerance)
    gpu::Buffer cage_, palette_, skinned_, influenceRanges_, influences_, morphRanges_, morphDeltas_, morphWeights_;
    uint32_t morphTargetCount_ = 0;
    gpu::Buffer stencilRanges_, stencilSources_, stencilWeights_, refined_;
    gpu::Buffer faces_, adjacencyRanges_, adjacentFaces_, ownedRanges_, ownedPolygons_, frameNeighbors_, disks_;
    gpu::Buffer nodes_, pass1_, final_, evaluations_, bruteStates_;
    std::vector<uint32_t> coarseReceivers_;  ///< Refinement::carry.receivers
    bool lastCoarse_ = false;                ///< the last frame used coarseReceivers
    gpu::Buffer receiverLeaves_, receiverVertices_, orderedLeaves_, carried_, carryRanges_, carrySources_, carryWeights_, refineList_, refineKeys_;
    gpu::Buffer surfacePoints_, surfaceTriangles_, clusters_;
    gpu::Buffer albedo_, radiance_, indirect_;  ///< indirect light: per vertex, per node, per vertex
    bool lastIndirect_ = false;
    gpu::Buffer darkness_;                   ///< per refined vertex (calibrateDarkness)
    std::vector<FrameInputs> darknessPoses_;  ///< PreparedScene::darknessPoses; empty when made from parts
    bool darknessCalibrated_ = false;
    double darknessMs_ = 0.0;
    /// What the last complete frame's occlusion was computed from (FrameInputs::reuseOcclusion).
    bool occlusionValid_ = false;
    std::vector<glm::mat4> lastPalette_;
    std::vector<float> lastMorphWeights_;
    OcclusionSettings lastOcclusion_;
    glm::vec4 lastBoundingSphere_{0.0f};
    OffscreenTarget target_;
    gpu::Timestamps timestamps_;
    std::unique_ptr<SkinPass> skin_;
    std::unique_ptr<StencilPass> refine_;
    std::unique_ptr<DisksPass> disksPass_;
    std::unique_ptr<RefitPass> refit_;
    std::unique_ptr<OcclusionPass> occlusion_;
    std::unique_ptr<CarryPass> carry_;
    std::unique_ptr<OrderPass> order_;
    std::unique_ptr<BaseColorTextures> textures_;
    std::unique_ptr<ShadePass> shade_;
    std::vector<uint32_t> triangles_;           ///< Refinement::triangles, for the depth maps
    std::unique_ptr<DepthMapPass> depthMaps_;   ///< made by the first frame with Method::DepthMaps
};

}  // namespace dao

// dao: the raster side: camera, offscreen colour+depth target with readback, and the shade pass.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "dao/geometry.h"
#include "dao/gpu.h"
#include "shared.h"

namespace dao {

struct Camera {
    glm::mat4 view{1.0f};
    glm::mat4 projection{1.0f};  ///< Vulkan clip space: y down, depth 0..1
    glm::vec3 position{0.0f};
    glm::mat4 viewProjection() const { return projection * view; }
};

/// A camera looking at the box [lo, hi] from the front-right and slightly above (+z towards the
/// viewer, y up), far enough that the whole box fits the vertical field of view.
Camera frameBounds(glm::vec3 lo, glm::vec3 hi, float aspect);

/// An offscreen colour (R8G8B8A8_SRGB) and depth (D32) image pair, plus a readback buffer.
class OffscreenTarget {
public:
    static constexpr VkFormat colorFormat = VK_FORMAT_R8G8B8A8_SRGB;
    static constexpr VkFormat depthFormat = VK_FORMAT_D32_SFLOAT;

    OffscreenTarget(gpu::Context& context, uint32_t width, uint32_t height);
    ~OffscreenTarget();
    OffscreenTarget(const OffscreenTarget&) = delete;
    OffscreenTarget& operator=(const OffscreenTarget&) = delete;

    /// Transitions the images and begins dynamic rendering with a clear.
    void beginRendering(VkCommandBuffer cmd, glm::vec4 clearColor);
    /// Ends rendering and copies the colour image into the readback buffer.
    void endRenderingAndCopy(VkCommandBuffer cmd);
    /// RGBA8 pixels of the last completed frame, rows top to bottom.
    std::vector<uint8_t> pixels();

    uint32_t width() const { return width_; }
    /// The colour image; after a frame it is in VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL (the viewer
    /// blits it to the swapchain; a later frame may overwrite it).
    VkImage colorImage() const { return images_[0]; }
    uint32_t height() const { return height_; }

private:
    void destroy();
    gpu::Context& context_;
    uint32_t width_, height_;
    VkImage images_[2] = {};
    VkDeviceMemory memory_[2] = {};
    VkImageView views_[2] = {};
    gpu::Buffer readback_;
};

/// The cage's base colour textures on the GPU: each image once, as R8G8B8A8_SRGB with a mip chain
/// blitted from its first level (when a texture samples it with mipmaps and the device can blit);
/// per texture its glTF sampler and a descriptor set (one combined image sampler, set 1 of the
/// shade pass). A 1x1 white texture stands for "no texture". Throws DeviceError when an image
/// exceeds the device's maxImageDimension2D.
class BaseColorTextures {
public:
    BaseColorTextures(gpu::Context& context, const std::vector<Image>& images, const std::vector<CageTexture>& textures);
    ~BaseColorTextures();
    BaseColorTextures(const BaseColorTextures&) = delete;
    BaseColorTextures& operator=(const BaseColorTextures&) = delete;

    VkDescriptorSetLayout setLayout() const { return setLayout_; }
    /// The set of cage texture `texture`; the white texture for -1.
    VkDescriptorSet set(int texture) const;

private:
    void destroy();
    struct GpuImage {
        VkImage image = VK_NULL_HANDLE;
        VkDeviceMemory memory = VK_NULL_HANDLE;
        VkImageView view = VK_NULL_HANDLE;
        uint32_t levels = 1;
    };
    struct Sampled {
        VkSampler sampler = VK_NULL_HANDLE;
        VkDescriptorSet set = VK_NULL_HANDLE;
    };
    gpu::Context& context_;
    VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    std::vector<GpuImage> images_;  ///< the white image first, then the cage's
    std::vector<Sampled> sets_;     ///< the white texture first, then the cage's
};

/// Shade (raster): draws the refined surface from the storage buffers (surface points, positions,
/// disk normals, accessibility and bent normals, cluster ids), index buffer = surface triangles,
/// one draw per run of triangles with the same base colour texture and culling
/// (SurfaceDraw::cullBackFaces: closed bodies cull their back faces, open surfaces show both).
class ShadePass {
public:
    ShadePass(gpu::Context& context, const gpu::Buffer& surfacePoints, const gpu::Buffer& positions,
              const gpu::Buffer& disks, const gpu::Buffer& occlusion, const gpu::Buffer& clusters,
              const gpu::Buffer& indirect, const gpu::Buffer& surfaceTriangles, std::vector<SurfaceDraw> draws,
              const BaseColorTextures& textures);
    ~ShadePass();
    ShadePass(const ShadePass&) = delete;
    ShadePass& operator=(const ShadePass&) = delete;

    /// Draws inside target.beginRendering()/endRenderingAndCopy(); without `textured` every
    /// surface samples the white texture (its factor and vertex colours stay). push.indirect
    /// picks the pipelines that add the indirect light (created by prepare, or here at first use).
    void record(VkCommandBuffer cmd, const shader::ShadePush& push, bool textured = true);
    /// Creates the pipelines a frame with (or without) indirect light draws with, so that no
    /// shader compile falls inside a timed pass.
    void prepare(bool indirect);

private:
    void destroy();
    gpu::Context& context_;
    const BaseColorTextures& textures_;
    VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    /// [indirect][cull]: without and with the indirect light (the shaders' DAO_SHADE_WITH_INDIRECT
    /// variant: its varying costs as much as the rest of the pass on llvmpipe, so frames without
    /// it draw without it); both sides drawn, or back faces culled.
    VkPipeline pipelines_[2][2] = {};
    VkDescriptorSet set_ = VK_NULL_HANDLE;
    VkBuffer indexBuffer_;
    std::vector<SurfaceDraw> draws_;
};

}  // namespace dao

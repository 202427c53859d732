// Depth-map pass (the outside-in baseline): shaders/depth_map.vert + depth_visibility.comp.
#include <algorithm>
#include <cmath>

#include "dao/error.h"
#include "dao/passes.h"
#include "depth_map_vert.h"
#include "depth_visibility_comp.h"

namespace dao {

namespace {

constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;
constexpr VkPipelineStageFlags2 kFragmentTests =
    VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
constexpr VkPipelineStageFlags2 kCompute = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
constexpr VkPipelineStageFlags2 kCopy = VK_PIPELINE_STAGE_2_COPY_BIT;

// The test point may lie 1.5 texels (times 1 + tan of its angle to the direction) behind the map's
// nearest surface. A vertex lies on its own triangles, so this slope-scaled bias alone keeps
// vertices in the open at exactly 1 (tests/test_depth_maps.cpp). Moving the point along its
// normal as well (normal-offset shadow maps) made it darker near occluders: by one texel, under
// the sphere of the sphere-plane scene 0.725 instead of 0.752 at 512 directions.
constexpr float kNormalOffset = 0.0f;
constexpr float kSlopeBias = 1.5f;

}  // namespace

std::vector<glm::vec3> depthMapDirections(uint32_t count) {
    std::vector<glm::vec3> out;
    out.reserve(count);
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (uint32_t k = 0; k < count; ++k) {
        const double z = 1.0 - (2.0 * k + 1.0) / count, r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double phi = golden * k;
        out.emplace_back(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
    }
    return out;
}

shader::DepthMapView depthMapView(glm::vec3 direction, glm::vec4 sphere, uint32_t resolution) {
    const glm::vec3 d = glm::normalize(direction), c(sphere);
    const float radius = sphere.w;
    const glm::vec3 helper = std::abs(d.z) < 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
    const glm::vec3 u = glm::normalize(glm::cross(helper, d)), v = glm::cross(d, u);
    // x = u.(p - c) / r, y = v.(p - c) / r, z = (r - d.(p - c)) / (2r): rows of the matrix.
    glm::mat4 m(0.0f);
    for (int k = 0; k < 3; ++k) {
        m[k][0] = u[k] / radius;
        m[k][1] = v[k] / radius;
        m[k][2] = -d[k] / (2.0f * radius);
    }
    m[3][0] = -glm::dot(u, c) / radius;
    m[3][1] = -glm::dot(v, c) / radius;
    m[3][2] = 0.5f + glm::dot(d, c) / (2.0f * radius);
    m[3][3] = 1.0f;
    shader::DepthMapView view{};
    view.viewProjection = m;
    view.direction = glm::vec4(d, 2.0f * radius / float(resolution));
    return view;
}

uint32_t DepthMapPass::batchFor(uint32_t resolution) {
    const uint64_t texels = uint64_t(resolution) * resolution;
    return uint32_t(std::clamp<uint64_t>((uint64_t(1) << 24) / texels, 1, 16));
}

DepthMapPass::DepthMapPass(gpu::Context& context, const gpu::Buffer& positions, const std::vector<uint32_t>& triangles,
                           const gpu::Buffer& disks, const gpu::Buffer& final, uint32_t vertexCount, uint32_t resolution)
    : context_(context),
      resolution_(resolution),
      batch_(batchFor(resolution)),
      vertexCount_(vertexCount),
      indexCount_(uint32_t(triangles.size())) {
    if (resolution < 16 || resolution > kMaxResolution)
        throw InputError("a depth map resolution of " + std::to_string(resolution) + " is outside 16.." +
                         std::to_string(kMaxResolution));
    VkFormatProperties format;
    vkGetPhysicalDeviceFormatProperties(context.physicalDevice, kDepthFormat, &format);
    const VkFormatFeatureFlags needed = VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_FORMAT_FEATURE_TRANSFER_SRC_BIT;
    if ((format.optimalTilingFeatures & needed) != needed)
        throw DeviceError(context.deviceName() + " cannot render D32_SFLOAT depth maps and copy them");
    try {
        triangles_ = gpu::storageBuffer(context, triangles.size() * sizeof(uint32_t));
        triangles_.upload(triangles);
        views_ = gpu::storageBuffer(context, kMaxDepthMapDirections * sizeof(shader::DepthMapView), gpu::MemoryUse::Upload);
        depths_ = gpu::storageBuffer(context, VkDeviceSize(batch_) * resolution * resolution * sizeof(float));
        sums_ = gpu::storageBuffer(context, VkDeviceSize(vertexCount) * sizeof(shader::DepthSum));

        VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
        info.imageType = VK_IMAGE_TYPE_2D;
        info.format = kDepthFormat;
        info.extent = {resolution, resolution, 1};
        info.mipLevels = 1;
        info.arrayLayers = 1;
        info.samples = VK_SAMPLE_COUNT_1_BIT;
        info.tiling = VK_IMAGE_TILING_OPTIMAL;
        info.usage = VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
        info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        gpu::checkCreate(vkCreateImage(context.device, &info, nullptr, &image_), image_, "vkCreateImage");
        VkMemoryRequirements req;
        vkGetImageMemoryRequirements(context.device, image_, &req);
        int type = context.findMemoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        if (type < 0) type = context.findMemoryType(req.memoryTypeBits, 0);
        if (type < 0) throw DeviceError("no Vulkan memory type for the depth map");
        VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        alloc.allocationSize = req.size;
        alloc.memoryTypeIndex = uint32_t(type);
        gpu::checkCreate(vkAllocateMemory(context.device, &alloc, nullptr, &memory_), memory_, "vkAllocateMemory (depth map)");
        gpu::check(vkBindImageMemory(context.device, image_, memory_, 0), "vkBindImageMemory");
        VkImageViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        viewInfo.image = image_;
        viewInfo.viewType = VK_IMAGE_VIEW_TYPE_2D;
        viewInfo.format = kDepthFormat;
        viewInfo.subresourceRange = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
        gpu::checkCreate(vkCreateImageView(context.device, &viewInfo, nullptr, &view_), view_, "vkCreateImageView");

        setLayout_ = gpu::createStorageSetLayout(context, DAO_DEPTH_MAP_BINDINGS, VK_SHADER_STAGE_VERTEX_BIT);
        VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(shader::DepthMapPush)};
        VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
        layoutInfo.setLayoutCount = 1;
        layoutInfo.pSetLayouts = &setLayout_;
        layoutInfo.pushConstantRangeCount = 1;
        layoutInfo.pPushConstantRanges = &range;
        gpu::checkCreate(vkCreatePipelineLayout(context.device, &layoutInfo, nullptr, &layout_), layout_, "vkCreatePipelineLayout");
        gpu::GraphicsPipelineDesc desc;
        desc.vertex = depth_map_vert_spv;
        desc.vertexBytes = sizeof(depth_map_vert_spv);
        desc.layout = layout_;
        desc.depthFormat = kDepthFormat;
        raster_ = gpu::createGraphicsPipeline(context, desc);
        rasterSet_ = context.allocateDescriptorSet(setLayout_);
        gpu::writeStorageSet(context, rasterSet_, DAO_DEPTH_MAP_BINDINGS,
                             {{DAO_DEPTH_MAP_POSITIONS, &positions}, {DAO_DEPTH_MAP_VIEWS, &views_}});

        lookup_ = std::make_unique<gpu::ComputePipeline>(context, depth_visibility_comp_spv, sizeof(depth_visibility_comp_spv),
                                                         DAO_DEPTH_VISIBILITY_BINDINGS, sizeof(shader::DepthVisibilityPush));
        lookupSet_ = lookup_->makeSet({{DAO_DEPTH_VISIBILITY_DISKS, &disks}, {DAO_DEPTH_VISIBILITY_DEPTHS, &depths_},
                                       {DAO_DEPTH_VISIBILITY_VIEWS, &views_}, {DAO_DEPTH_VISIBILITY_SUMS, &sums_},
                                       {DAO_DEPTH_VISIBILITY_FINAL, &final}});
    } catch (...) {
        destroy();
        throw;
    }
}

DepthMapPass::~DepthMapPass() { destroy(); }

void DepthMapPass::destroy() {
    lookup_.reset();
    if (rasterSet_) vkFreeDescriptorSets(context_.device, context_.descriptorPool, 1, &rasterSet_);
    vkDestroyPipeline(context_.device, raster_, nullptr);
    vkDestroyPipelineLayout(context_.device, layout_, nullptr);
    vkDestroyDescriptorSetLayout(context_.device, setLayout_, nullptr);
    if (view_) vkDestroyImageView(context_.device, view_, nullptr);
    if (image_) vkDestroyImage(context_.device, image_, nullptr);
    if (memory_) vkFreeMemory(context_.device, memory_, nullptr);
    rasterSet_ = VK_NULL_HANDLE;
    raster_ = VK_NULL_HANDLE;
    layout_ = VK_NULL_HANDLE;
    setLayout_ = VK_NULL_HANDLE;
    view_ = VK_NULL_HANDLE;
    image_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
}

void DepthMapPass::prepare(uint32_t directions, glm::vec4 sphere) {
    if (directions == 0 || directions > kMaxDepthMapDirections)
        throw InputError("depth maps need 1.." + std::to_string(kMaxDepthMapDirections) + " directions (not " +
                         std::to_string(directions) + ")");
    if (!(sphere.w > 0.0f) || !std::isfinite(sphere.w) || !std::isfinite(sphere.x + sphere.y + sphere.z))
        throw InputError("depth maps need the scene's bounding sphere (FrameInputs::boundingSphere)");
    std::vector<shader::DepthMapView> views;
    for (const glm::vec3& d : depthMapDirections(directions)) views.push_back(depthMapView(d, sphere, resolution_));
    views_.upload(views);
    directions_ = directions;
}

void DepthMapPass::record(VkCommandBuffer cmd) {
    // The refined positions and the disks come from the compute passes before.
    gpu::memoryBarrier(cmd, kCompute, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT | kCompute,
                       VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
    const VkDeviceSize mapBytes = VkDeviceSize(resolution_) * resolution_ * sizeof(float);
    for (uint32_t first = 0; first < directions_; first += batch_) {
        const uint32_t count = std::min(batch_, directions_ - first);
        for (uint32_t k = 0; k < count; ++k) {
            // The previous copy must have read the image before it is cleared again.
            gpu::imageBarrier(cmd, image_, VK_IMAGE_ASPECT_DEPTH_BIT, kCopy, VK_ACCESS_2_TRANSFER_READ_BIT, kFragmentTests,
                              VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                              VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL);
            VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
            depth.imageView = view_;
            depth.imageLayout = VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL;
            depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
            depth.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
            depth.clearValue.depthStencil = {1.0f, 0};
            VkRenderingInfo info{VK_STRUCTURE_TYPE_RENDERING_INFO};
            info.renderArea = {{0, 0}, {resolution_, resolution_}};
            info.layerCount = 1;
            info.pDepthAttachment = &depth;
            vkCmdBeginRendering(cmd, &info);
            const VkViewport viewport{0.0f, 0.0f, float(resolution_), float(resolution_), 0.0f, 1.0f};
            const VkRect2D scissor{{0, 0}, {resolution_, resolution_}};
            vkCmdSetViewport(cmd, 0, 1, &viewport);
            vkCmdSetScissor(cmd, 0, 1, &scissor);
            vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, raster_);
            vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &rasterSet_, 0, nullptr);
            const shader::DepthMapPush push{first + k};
            vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT, 0, sizeof(push), &push);
            vkCmdBindIndexBuffer(cmd, triangles_.handle(), 0, VK_INDEX_TYPE_UINT32);
            vkCmdDrawIndexed(cmd, indexCount_, 1, 0, 0, 0);
            vkCmdEndRendering(cmd);
            gpu::imageBarrier(cmd, image_, VK_IMAGE_ASPECT_DEPTH_BIT, kFragmentTests,
                              VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT, kCopy, VK_ACCESS_2_TRANSFER_READ_BIT,
                              VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
            VkBufferImageCopy region{};
            region.bufferOffset = k * mapBytes;
            region.imageSubresource = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0, 1};
            region.imageExtent = {resolution_, resolution_, 1};
            vkCmdCopyImageToBuffer(cmd, image_, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, depths_.handle(), 1, &region);
        }
        gpu::memoryBarrier(cmd, kCopy, VK_ACCESS_2_TRANSFER_WRITE_BIT, kCompute, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
        shader::DepthVisibilityPush push{};
        push.vertexCount = vertexCount_;
        push.firstView = first;
        push.viewCount = count;
        push.resolution = resolution_;
        push.first = first == 0 ? 1u : 0u;
        push.last = first + count >= directions_ ? 1u : 0u;
        push.normalOffset = kNormalOffset;
        push.slopeBias = kSlopeBias;
        lookup_->dispatch(cmd, lookupSet_, &push, vertexCount_);
        // The next batch's copies overwrite the depths this lookup read, and its lookup reads the sums.
        gpu::memoryBarrier(cmd, kCompute, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, kCompute | kCopy,
                           VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT |
                               VK_ACCESS_2_TRANSFER_WRITE_BIT);
    }
}

}  // namespace dao

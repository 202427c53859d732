// Offscreen colour + depth target, layout transitions, and readback of the colour image.
#include "dao/error.h"
#include "dao/render.h"

namespace dao {

OffscreenTarget::OffscreenTarget(gpu::Context& context, uint32_t width, uint32_t height)
    : context_(context), width_(width), height_(height) {
    if (width == 0 || height == 0 || width > context.properties.limits.maxImageDimension2D ||
        height > context.properties.limits.maxImageDimension2D)
        throw InputError("an image of " + std::to_string(width) + "x" + std::to_string(height) + " pixels" +
                         " is outside what the device renders (1.." +
                         std::to_string(context.properties.limits.maxImageDimension2D) + ")");
    try {
        const VkFormat formats[2] = {colorFormat, depthFormat};
        const VkImageUsageFlags usages[2] = {VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                             VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT};
        const VkImageAspectFlags aspects[2] = {VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_ASPECT_DEPTH_BIT};
        for (int i = 0; i < 2; ++i) {
            VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
            info.imageType = VK_IMAGE_TYPE_2D;
            info.format = formats[i];
            info.extent = {width, height, 1};
            info.mipLevels = 1;
            info.arrayLayers = 1;
            info.samples = VK_SAMPLE_COUNT_1_BIT;
            info.tiling = VK_IMAGE_TILING_OPTIMAL;
            info.usage = usages[i];
            info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
            gpu::checkCreate(vkCreateImage(context.device, &info, nullptr, &images_[i]), images_[i], "vkCreateImage");
            VkMemoryRequirements req;
            vkGetImageMemoryRequirements(context.device, images_[i], &req);
            int type = context.findMemoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
            if (type < 0) type = context.findMemoryType(req.memoryTypeBits, 0);
            if (type < 0) throw DeviceError("no Vulkan memory type for the offscreen image");
            VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
            alloc.allocationSize = req.size;
            alloc.memoryTypeIndex = static_cast<uint32_t>(type);
            gpu::checkCreate(vkAllocateMemory(context.device, &alloc, nullptr, &memory_[i]), memory_[i], "vkAllocateMemory (image)");
            gpu::check(vkBindImageMemory(context.device, images_[i], memory_[i], 0), "vkBindImageMemory");
            VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
            view.image = images_[i];
            view.viewType = VK_IMAGE_VIEW_TYPE_2D;
            view.format = formats[i];
            view.subresourceRange = {aspects[i], 0, 1, 0, 1};
            gpu::checkCreate(vkCreateImageView(context.device, &view, nullptr, &views_[i]), views_[i], "vkCreateImageView");
        }
        readback_ = gpu::Buffer(context, VkDeviceSize(width) * height * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                gpu::MemoryUse::Readback);
    } catch (...) {
        destroy();  // what was created before the failure
        throw;
    }
}

OffscreenTarget::~OffscreenTarget() {
    destroy();
}

void OffscreenTarget::destroy() {
    for (int i = 0; i < 2; ++i) {
        if (views_[i]) vkDestroyImageView(context_.device, views_[i], nullptr);
        if (images_[i]) vkDestroyImage(context_.device, images_[i], nullptr);
        if (memory_[i]) vkFreeMemory(context_.device, memory_[i], nullptr);
    }
}

void OffscreenTarget::beginRendering(VkCommandBuffer cmd, glm::vec4 clearColor) {
    // The previous frame's copy or a viewer's blit (transfer reads) must finish before the image
    // is cleared again.
    gpu::imageBarrier(cmd, images_[0], VK_IMAGE_ASPECT_COLOR_BIT,
                      VK_PIPELINE_STAGE_2_COPY_BIT | VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                      VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                      VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    gpu::imageBarrier(cmd, images_[1], VK_IMAGE_ASPECT_DEPTH_BIT,
                      VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                      VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT,
                      VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT,
                      VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL);

    VkRenderingAttachmentInfo color{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    color.imageView = views_[0];
    color.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    color.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    color.clearValue.color = {{clearColor.r, clearColor.g, clearColor.b, clearColor.a}};
    VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depth.imageView = views_[1];
    depth.imageLayout = VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL;
    depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depth.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depth.clearValue.depthStencil = {1.0f, 0};
    VkRenderingInfo info{VK_STRUCTURE_TYPE_RENDERING_INFO};
    info.renderArea = {{0, 0}, {width_, height_}};
    info.layerCount = 1;
    info.colorAttachmentCount = 1;
    info.pColorAttachments = &color;
    info.pDepthAttachment = &depth;
    vkCmdBeginRendering(cmd, &info);

    VkViewport viewport{0.0f, 0.0f, float(width_), float(height_), 0.0f, 1.0f};
    VkRect2D scissor{{0, 0}, {width_, height_}};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
}

void OffscreenTarget::endRenderingAndCopy(VkCommandBuffer cmd) {
    vkCmdEndRendering(cmd);
    gpu::imageBarrier(cmd, images_[0], VK_IMAGE_ASPECT_COLOR_BIT, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                      VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT,
                      VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width_, height_, 1};
    vkCmdCopyImageToBuffer(cmd, images_[0], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.handle(), 1, &region);
    gpu::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                       VK_ACCESS_2_HOST_READ_BIT);
}

std::vector<uint8_t> OffscreenTarget::pixels() {
    std::vector<uint8_t> out(size_t(width_) * height_ * 4);
    readback_.download(out.data(), out.size());
    return out;
}

}  // namespace dao

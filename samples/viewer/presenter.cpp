// dao-viewer's swapchain: creation and recreation (resize, minimise, out of date), blit + UI pass,
// presentation. One frame in flight: the renderer already waits for its own work every frame.
#include "presenter.h"

#include <GLFW/glfw3.h>

#include <algorithm>

#include "dao/error.h"

namespace dao::viewer {

Presenter::Presenter(gpu::Context& context, GLFWwindow* window, bool vsync)
    : context_(context), window_(window), vsync_(vsync) {
    try {
        createSurface();
        uint32_t count = 0;
        vkGetPhysicalDeviceSurfaceFormatsKHR(context.physicalDevice, surface_, &count, nullptr);
        std::vector<VkSurfaceFormatKHR> formats(count);
        vkGetPhysicalDeviceSurfaceFormatsKHR(context.physicalDevice, surface_, &count, formats.data());
        if (formats.empty()) throw DeviceError("the window surface offers no formats");
        format_ = formats[0];
        for (const VkSurfaceFormatKHR& f : formats)
            if (f.format == VK_FORMAT_B8G8R8A8_SRGB || f.format == VK_FORMAT_R8G8B8A8_SRGB) format_ = f;

        // The UI pass draws over the blitted image: load it, leave it ready to present.
        VkAttachmentDescription attachment{};
        attachment.format = format_.format;
        attachment.samples = VK_SAMPLE_COUNT_1_BIT;
        attachment.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
        attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        attachment.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
        attachment.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
        attachment.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        attachment.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
        VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
        VkSubpassDescription subpass{};
        subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
        subpass.colorAttachmentCount = 1;
        subpass.pColorAttachments = &ref;
        VkSubpassDependency dependency{};
        dependency.srcSubpass = VK_SUBPASS_EXTERNAL;
        dependency.dstSubpass = 0;
        dependency.srcStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
        dependency.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        dependency.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
        dependency.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
        VkRenderPassCreateInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
        rp.attachmentCount = 1;
        rp.pAttachments = &attachment;
        rp.subpassCount = 1;
        rp.pSubpasses = &subpass;
        rp.dependencyCount = 1;
        rp.pDependencies = &dependency;
        gpu::checkCreate(vkCreateRenderPass(context.device, &rp, nullptr, &renderPass_), renderPass_, "vkCreateRenderPass");

        VkSemaphoreCreateInfo semInfo{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        gpu::checkCreate(vkCreateSemaphore(context.device, &semInfo, nullptr, &acquired_), acquired_, "vkCreateSemaphore");
        VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        fenceInfo.flags = VK_FENCE_CREATE_SIGNALED_BIT;
        gpu::checkCreate(vkCreateFence(context.device, &fenceInfo, nullptr, &fence_), fence_, "vkCreateFence");
        VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
        alloc.commandPool = context.commandPool;
        alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
        alloc.commandBufferCount = 1;
        gpu::checkCreate(vkAllocateCommandBuffers(context.device, &alloc, &cmd_), cmd_, "vkAllocateCommandBuffers");
        create();
    } catch (...) {
        destroy();  // what was created before the failure
        throw;
    }
}

Presenter::~Presenter() {
    destroy();
}

void Presenter::destroy() {
    vkDeviceWaitIdle(context_.device);
    destroySwapchain();
    if (swapchain_) vkDestroySwapchainKHR(context_.device, swapchain_, nullptr);
    if (surface_) vkDestroySurfaceKHR(context_.instance, surface_, nullptr);
    if (cmd_) vkFreeCommandBuffers(context_.device, context_.commandPool, 1, &cmd_);
    vkDestroyFence(context_.device, fence_, nullptr);
    vkDestroySemaphore(context_.device, acquired_, nullptr);
    vkDestroyRenderPass(context_.device, renderPass_, nullptr);
}

void Presenter::createSurface() {
    gpu::check(glfwCreateWindowSurface(context_.instance, window_, nullptr, &surface_), "glfwCreateWindowSurface");
    VkBool32 supported = VK_FALSE;
    gpu::check(
        vkGetPhysicalDeviceSurfaceSupportKHR(context_.physicalDevice, context_.queueFamily, surface_, &supported),
        "vkGetPhysicalDeviceSurfaceSupportKHR");
    if (!supported) {
        vkDestroySurfaceKHR(context_.instance, surface_, nullptr);
        surface_ = VK_NULL_HANDLE;
        throw DeviceError(context_.deviceName() + " cannot present to this window");
    }
}

void Presenter::recreateSurface() {
    // The swapchain belongs to the old surface: both go, then both come back.
    vkDeviceWaitIdle(context_.device);
    destroySwapchain();
    if (swapchain_) vkDestroySwapchainKHR(context_.device, swapchain_, nullptr);
    swapchain_ = VK_NULL_HANDLE;
    vkDestroySurfaceKHR(context_.instance, surface_, nullptr);
    surface_ = VK_NULL_HANDLE;
    surfaceLost_ = false;
    createSurface();
    uint32_t count = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(context_.physicalDevice, surface_, &count, nullptr);
    std::vector<VkSurfaceFormatKHR> formats(count);
    vkGetPhysicalDeviceSurfaceFormatsKHR(context_.physicalDevice, surface_, &count, formats.data());
    const bool same = std::any_of(formats.begin(), formats.end(), [&](const VkSurfaceFormatKHR& f) {
        return f.format == format_.format && f.colorSpace == format_.colorSpace;
    });
    // The render pass (and Dear ImGui's pipeline) were made for the old format.
    if (!same) throw DeviceError("the window's surface was lost and its replacement offers another format");
    create();
}

void Presenter::destroySwapchain() {
    for (VkFramebuffer f : framebuffers_) vkDestroyFramebuffer(context_.device, f, nullptr);
    for (VkImageView v : views_) vkDestroyImageView(context_.device, v, nullptr);
    for (VkSemaphore s : rendered_) vkDestroySemaphore(context_.device, s, nullptr);
    framebuffers_.clear();
    views_.clear();
    rendered_.clear();
    images_.clear();
}

void Presenter::create() {
    vkDeviceWaitIdle(context_.device);
    VkSurfaceCapabilitiesKHR caps;
    VkResult r = vkGetPhysicalDeviceSurfaceCapabilitiesKHR(context_.physicalDevice, surface_, &caps);
    if (r == VK_ERROR_SURFACE_LOST_KHR) {
        surfaceLost_ = true;  // present() replaces the surface and calls create() again
        return;
    }
    gpu::check(r, "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    extent_ = caps.currentExtent.width != UINT32_MAX
                  ? caps.currentExtent
                  : VkExtent2D{std::clamp(uint32_t(w), caps.minImageExtent.width, caps.maxImageExtent.width),
                               std::clamp(uint32_t(h), caps.minImageExtent.height, caps.maxImageExtent.height)};
    if (extent_.width == 0 || extent_.height == 0) return;  // minimised: try again later
    uint32_t images = caps.minImageCount + 1;
    if (caps.maxImageCount > 0) images = std::min(images, caps.maxImageCount);
    VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR;  // always available: vsync
    if (!vsync_) {
        uint32_t count = 0;
        vkGetPhysicalDeviceSurfacePresentModesKHR(context_.physicalDevice, surface_, &count, nullptr);
        std::vector<VkPresentModeKHR> modes(count);
        vkGetPhysicalDeviceSurfacePresentModesKHR(context_.physicalDevice, surface_, &count, modes.data());
        for (VkPresentModeKHR m : modes)
            if (m == VK_PRESENT_MODE_IMMEDIATE_KHR || m == VK_PRESENT_MODE_MAILBOX_KHR) mode = m;
    }
    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = surface_;
    info.minImageCount = images;
    info.imageFormat = format_.format;
    info.imageColorSpace = format_.colorSpace;
    info.imageExtent = extent_;
    info.imageArrayLayers = 1;
    info.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = caps.currentTransform;
    info.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    info.presentMode = mode;
    info.clipped = VK_TRUE;
    info.oldSwapchain = swapchain_;
    VkSwapchainKHR fresh = VK_NULL_HANDLE;
    r = vkCreateSwapchainKHR(context_.device, &info, nullptr, &fresh);
    if (r == VK_ERROR_SURFACE_LOST_KHR) {
        surfaceLost_ = true;
        return;
    }
    gpu::check(r, "vkCreateSwapchainKHR");
    destroySwapchain();
    if (swapchain_) vkDestroySwapchainKHR(context_.device, swapchain_, nullptr);
    swapchain_ = fresh;
    uint32_t count = 0;
    vkGetSwapchainImagesKHR(context_.device, swapchain_, &count, nullptr);
    images_.resize(count);
    vkGetSwapchainImagesKHR(context_.device, swapchain_, &count, images_.data());
    for (VkImage image : images_) {
        VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        view.image = image;
        view.viewType = VK_IMAGE_VIEW_TYPE_2D;
        view.format = format_.format;
        view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        VkImageView v = VK_NULL_HANDLE;
        gpu::checkCreate(vkCreateImageView(context_.device, &view, nullptr, &v), v, "vkCreateImageView");
        views_.push_back(v);
        VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
        fb.renderPass = renderPass_;
        fb.attachmentCount = 1;
        fb.pAttachments = &v;
        fb.width = extent_.width;
        fb.height = extent_.height;
        fb.layers = 1;
        VkFramebuffer f = VK_NULL_HANDLE;
        gpu::checkCreate(vkCreateFramebuffer(context_.device, &fb, nullptr, &f), f, "vkCreateFramebuffer");
        framebuffers_.push_back(f);
        VkSemaphoreCreateInfo semInfo{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        VkSemaphore s = VK_NULL_HANDLE;
        gpu::checkCreate(vkCreateSemaphore(context_.device, &semInfo, nullptr, &s), s, "vkCreateSemaphore");
        rendered_.push_back(s);
    }
    outOfDate_ = false;
}

bool Presenter::present(VkImage source, VkExtent2D sourceExtent, const std::function<void(VkCommandBuffer)>& drawUi) {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    if (w == 0 || h == 0) return false;  // minimised
    if (surfaceLost_) {
        recreateSurface();
        if (surfaceLost_) return false;  // lost again: try next frame
    }
    if (outOfDate_ || images_.empty() || uint32_t(w) != extent_.width || uint32_t(h) != extent_.height) create();
    if (images_.empty()) return false;
    gpu::check(vkWaitForFences(context_.device, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    uint32_t index = 0;
    VkResult r = vkAcquireNextImageKHR(context_.device, swapchain_, UINT64_MAX, acquired_, VK_NULL_HANDLE, &index);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
        outOfDate_ = true;
        return false;
    }
    if (r == VK_ERROR_SURFACE_LOST_KHR) {
        surfaceLost_ = true;  // replaced at the next call
        return false;
    }
    if (r != VK_SUBOPTIMAL_KHR) gpu::check(r, "vkAcquireNextImageKHR");
    gpu::check(vkResetFences(context_.device, 1, &fence_), "vkResetFences");

    gpu::check(vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    gpu::check(vkBeginCommandBuffer(cmd_, &begin), "vkBeginCommandBuffer");
    const VkImage target = images_[index];
    // The offscreen image was last written as a colour attachment and read by a copy.
    gpu::imageBarrier(cmd_, source, VK_IMAGE_ASPECT_COLOR_BIT,
                      VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_2_COPY_BIT,
                      VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_BLIT_BIT,
                      VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                      VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    gpu::imageBarrier(cmd_, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_NONE,
                      VK_PIPELINE_STAGE_2_CLEAR_BIT | VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    // Scale the offscreen image into the window, keeping its aspect ratio (letterboxed).
    const float scale =
        std::min(float(extent_.width) / float(sourceExtent.width), float(extent_.height) / float(sourceExtent.height));
    const int32_t dw = std::max(1, int32_t(sourceExtent.width * scale)),
                  dh = std::max(1, int32_t(sourceExtent.height * scale));
    const int32_t dx = (int32_t(extent_.width) - dw) / 2, dy = (int32_t(extent_.height) - dh) / 2;
    VkClearColorValue black{{0.1f, 0.1f, 0.12f, 1.0f}};
    VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    vkCmdClearColorImage(cmd_, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &black, 1, &range);
    gpu::imageBarrier(cmd_, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_PIPELINE_STAGE_2_CLEAR_BIT,
                      VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.srcOffsets[1] = {int32_t(sourceExtent.width), int32_t(sourceExtent.height), 1};
    blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.dstOffsets[0] = {dx, dy, 0};
    blit.dstOffsets[1] = {dx + dw, dy + dh, 1};
    vkCmdBlitImage(cmd_, source, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                   &blit, VK_FILTER_LINEAR);
    gpu::imageBarrier(cmd_, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_PIPELINE_STAGE_2_BLIT_BIT,
                      VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                      VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rp.renderPass = renderPass_;
    rp.framebuffer = framebuffers_[index];
    rp.renderArea = {{0, 0}, extent_};
    vkCmdBeginRenderPass(cmd_, &rp, VK_SUBPASS_CONTENTS_INLINE);
    drawUi(cmd_);
    vkCmdEndRenderPass(cmd_);
    gpu::check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");

    const VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_ALL_COMMANDS_BIT;
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.waitSemaphoreCount = 1;
    submit.pWaitSemaphores = &acquired_;
    submit.pWaitDstStageMask = &waitStage;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd_;
    submit.signalSemaphoreCount = 1;
    submit.pSignalSemaphores = &rendered_[index];
    gpu::check(vkQueueSubmit(context_.queue, 1, &submit, fence_), "vkQueueSubmit");
    VkPresentInfoKHR presentInfo{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    presentInfo.waitSemaphoreCount = 1;
    presentInfo.pWaitSemaphores = &rendered_[index];
    presentInfo.swapchainCount = 1;
    presentInfo.pSwapchains = &swapchain_;
    presentInfo.pImageIndices = &index;
    r = vkQueuePresentKHR(context_.queue, &presentInfo);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR)
        outOfDate_ = true;
    else if (r != VK_ERROR_SURFACE_LOST_KHR)
        gpu::check(r, "vkQueuePresentKHR");  // VK_ERROR_DEVICE_LOST among others: a DeviceError
    // The renderer reuses its offscreen image next frame: wait until the blit has read it.
    gpu::check(vkWaitForFences(context_.device, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    if (r == VK_ERROR_SURFACE_LOST_KHR) {
        surfaceLost_ = true;  // replaced at the next call
        return false;
    }
    return true;
}

}  // namespace dao::viewer

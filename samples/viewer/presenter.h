// dao-viewer: the swapchain. Each frame blits the renderer's offscreen image into the next
// swapchain image (scaled to the window), then draws the UI on top in a render pass, and presents.
#pragma once

#include <functional>
#include <vector>

#include <vulkan/vulkan.h>

#include "dao/gpu.h"

struct GLFWwindow;

namespace dao::viewer {

class Presenter {
public:
    /// Creates the window's surface (and owns it) and a swapchain for it.
    Presenter(gpu::Context& context, GLFWwindow* window, bool vsync);
    ~Presenter();
    Presenter(const Presenter&) = delete;
    Presenter& operator=(const Presenter&) = delete;

    /// Shows `source` (in TRANSFER_SRC_OPTIMAL) with the UI drawn by `drawUi` on top. Returns false
    /// when nothing was shown: the window is minimised, or the swapchain was out of date or its
    /// surface lost (they are recreated; the next call shows again).
    bool present(VkImage source, VkExtent2D sourceExtent, const std::function<void(VkCommandBuffer)>& drawUi);

    VkRenderPass renderPass() const { return renderPass_; }
    uint32_t imageCount() const { return static_cast<uint32_t>(images_.size()); }

    /// Replaces the surface and its swapchain: what present() does after VK_ERROR_SURFACE_LOST_KHR
    /// (public for the viewer's --exercise-window test hook).
    void recreateSurface();

private:
    void createSurface();
    void create();
    void destroy();
    void destroySwapchain();

    gpu::Context& context_;
    GLFWwindow* window_;
    VkSurfaceKHR surface_ = VK_NULL_HANDLE;
    bool vsync_;
    VkSurfaceFormatKHR format_{};
    VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
    VkExtent2D extent_{};
    std::vector<VkImage> images_;
    std::vector<VkImageView> views_;
    std::vector<VkFramebuffer> framebuffers_;
    VkRenderPass renderPass_ = VK_NULL_HANDLE;
    VkSemaphore acquired_ = VK_NULL_HANDLE;
    std::vector<VkSemaphore> rendered_;  ///< one per swapchain image
    VkFence fence_ = VK_NULL_HANDLE;
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;
    bool outOfDate_ = false;
    bool surfaceLost_ = false;  ///< replace the surface before the next frame
};

}  // namespace dao::viewer

// dao: the thin Vulkan layer. Instance and device selection (CPU devices such as lavapipe are
// accepted; no surface is needed), the validation messenger, buffers, pipelines, command submission
// and GPU timestamp scopes. Error checks throw and stay in release builds.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace dao::gpu {

/// Throws DeviceError "what failed: VK_ERROR_..." when result is not VK_SUCCESS.
void check(VkResult result, const char* what);

/// check() for a vkCreate*/vkAllocate* call that wrote `handle`: on failure the handle is reset to
/// VK_NULL_HANDLE first (the specification leaves it undefined), so cleanup code that destroys
/// every non-null handle stays safe.
template <class Handle>
void checkCreate(VkResult result, Handle& handle, const char* what) {
    if (result != VK_SUCCESS) handle = VK_NULL_HANDLE;
    check(result, what);
}

const char* resultName(VkResult result);

struct ContextOptions {
    /// Empty: prefer a discrete GPU, then integrated, virtual, CPU. A decimal index into the
    /// device list, or a case-insensitive substring of the device name.
    std::string device;
    /// Khronos validation layer with synchronization validation; every message is counted.
    bool validate = false;
    /// Extra instance extensions (the viewer's surface extensions).
    std::vector<const char*> instanceExtensions;
    /// Extra device extensions (VK_KHR_swapchain for the viewer).
    std::vector<const char*> deviceExtensions;
    /// Print validation messages on stderr as they arrive.
    bool printMessages = true;
};

/// Names of the physical devices in enumeration order (what --device INDEX refers to).
std::vector<std::string> listDevices();

/// The instance, one device and its universal queue, a command pool and a descriptor pool.
class Context {
public:
    explicit Context(const ContextOptions& options);
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    uint32_t queueFamily = 0;
    VkCommandPool commandPool = VK_NULL_HANDLE;
    VkDescriptorPool descriptorPool = VK_NULL_HANDLE;
    VkPhysicalDeviceProperties properties{};
    VkPhysicalDeviceMemoryProperties memoryProperties{};
    /// Limits every Buffer checks before it allocates, so that a scene too large for the device
    /// is refused with a DeviceError naming the limit instead of failing (or losing the device)
    /// later. Tests lower them to exercise those paths.
    VkDeviceSize maxAllocationSize = 0;  ///< VkPhysicalDeviceVulkan11Properties::maxMemoryAllocationSize
    uint32_t subgroupSize = 0;  ///< lanes that run in lockstep (8 on llvmpipe with AVX2, 32 on NVIDIA)
    std::array<VkDeviceSize, VK_MAX_MEMORY_HEAPS> heapBytesInUse{};  ///< allocated by dao's Buffers

    std::string deviceName() const { return properties.deviceName; }
    /// Validation messages (warnings and errors) reported so far; 0 when validation is off.
    uint32_t validationMessageCount() const { return messageCount_; }

    /// Memory type index with the required bits and flags; -1 when none.
    int findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags flags) const;

    /// Records commands into a fresh command buffer, submits it and waits for completion.
    void submitAndWait(const std::function<void(VkCommandBuffer)>& record);

    /// Allocates a descriptor set of `layout` from the context's pool.
    VkDescriptorSet allocateDescriptorSet(VkDescriptorSetLayout layout);

private:
    void destroy();
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    uint32_t messageCount_ = 0;
    bool printMessages_ = true;
    static VkBool32 VKAPI_PTR onMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                        VkDebugUtilsMessageTypeFlagsEXT types,
                                        const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);
};

enum class MemoryUse {
    Device,    ///< device-local; filled with upload() through a staging buffer when not mappable
    Upload,    ///< host-visible, coherent, persistently mapped (per-frame CPU data)
    Readback,  ///< host-visible, cached if possible, persistently mapped
    Staging,   ///< host-visible and coherent, never the small device-local BAR heap
};

/// A buffer with its own memory allocation. Move-only; frees itself.
class Buffer {
public:
    Buffer() = default;
    Buffer(Context& context, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use);
    ~Buffer();
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&& other) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    VkBuffer handle() const { return buffer_; }
    VkDeviceSize size() const { return size_; }
    void* mapped() const { return mapped_; }

    /// Copies bytes to the start of the buffer (directly when mapped, else through staging).
    void upload(const void* data, VkDeviceSize bytes);
    template <class T>
    void upload(const std::vector<T>& v) {
        upload(v.data(), v.size() * sizeof(T));
    }
    /// Copies the buffer's first bytes back to the host (directly when mapped, else via staging).
    void download(void* data, VkDeviceSize bytes);

private:
    void release();
    Context* context_ = nullptr;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0;
    void* mapped_ = nullptr;
    VkDeviceSize allocated_ = 0;  ///< bytes of memory_, counted in Context::heapBytesInUse[heap_]
    uint32_t heap_ = 0;
};

/// Storage buffer usable by compute and graphics passes and as a transfer source/destination.
/// Zero-sized requests get 16 bytes, so empty scenes parts still bind something valid.
Buffer storageBuffer(Context& context, VkDeviceSize bytes, MemoryUse use = MemoryUse::Device);

/// A buffer at a binding of a pass's descriptor set (the binding names are in shared.h): a storage
/// buffer, or with a texel format a uniform texel buffer, the whole buffer seen as texels of that
/// format (VK_FORMAT_R32G32B32A32_SFLOAT, _UINT, R32G32_UINT or R32_UINT) for the shader's texelFetch. On
/// llvmpipe a fetch at per-lane indices is one vector gather, where a storage-buffer load at
/// per-lane indices is a loop over the lanes with a bounds check per lane and component.
struct Binding {
    uint32_t binding;
    const Buffer* buffer;
    VkFormat texelFormat = VK_FORMAT_UNDEFINED;
};

/// A compute pipeline whose set 0 is `bindings` buffers (storage buffers, and uniform texel buffers
/// at the bindings whose bit is set in `texelBindings`) and which takes `pushBytes` of push
/// constants.
class ComputePipeline {
public:
    /// `specialization`: the values of the shader's specialization constants 0, 1, ... (32-bit
    /// each: uint, or bool as 0 / 1), which the driver folds into the compiled pipeline.
    ComputePipeline(Context& context, const uint32_t* spirv, size_t spirvBytes, uint32_t bindings, uint32_t pushBytes,
                    const std::vector<uint32_t>& specialization = {}, uint32_t texelBindings = 0);
    ~ComputePipeline();
    ComputePipeline(const ComputePipeline&) = delete;
    ComputePipeline& operator=(const ComputePipeline&) = delete;

    /// A descriptor set with each buffer at its binding; every binding 0 .. n-1 must be given once,
    /// with a texel format exactly at the texel bindings. The pipeline owns the texel views.
    VkDescriptorSet makeSet(const std::vector<Binding>& buffers);
    /// Binds, pushes constants and dispatches ceil(count / DAO_GROUP_SIZE) groups, as a 2-D grid
    /// (groupGrid) when they exceed the device's maxComputeWorkGroupCount[0].
    void dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, uint32_t count);

    VkPipeline pipeline = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
    uint32_t pushBytes = 0;

private:
    void create(const uint32_t* spirv, size_t spirvBytes, uint32_t bindings, const std::vector<uint32_t>& specialization);
    void destroy();
    Context& context_;
    uint32_t bindings_ = 0;
    uint32_t texelBindings_ = 0;
    std::vector<VkDescriptorSet> sets_;  ///< freed with the pipeline
    std::vector<VkBufferView> views_;    ///< the texel bindings' views, destroyed with the pipeline
};

/// Workgroup counts of a 1-D pass over `count` items: one row of ceil(count / DAO_GROUP_SIZE)
/// groups, or rows of at most maxComputeWorkGroupCount[0] (shared.h's DAO_INVOCATION_INDEX folds
/// them back). Throws DeviceError when even maxComputeWorkGroupCount[1] rows cannot hold them.
struct GroupGrid {
    uint32_t x, y;
};
GroupGrid groupGrid(const VkPhysicalDeviceLimits& limits, uint32_t count);

VkShaderModule createShaderModule(Context& context, const uint32_t* spirv, size_t bytes);

/// What differs between dao's raster pipelines. All of them draw triangle lists without vertex
/// inputs (vertex pulling), both faces, filled, with a LESS depth test that writes depth, and a
/// dynamic viewport and scissor, through dynamic rendering.
struct GraphicsPipelineDesc {
    const uint32_t* vertex = nullptr;
    size_t vertexBytes = 0;
    const uint32_t* fragment = nullptr;  ///< none: a depth-only pipeline
    size_t fragmentBytes = 0;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VkFormat colorFormat = VK_FORMAT_UNDEFINED;  ///< the one colour attachment's; UNDEFINED: none
    VkFormat depthFormat = VK_FORMAT_UNDEFINED;
    VkCullModeFlags cullMode = VK_CULL_MODE_NONE;  ///< front faces wind counter-clockwise
};
VkPipeline createGraphicsPipeline(Context& context, const GraphicsPipelineDesc& desc);

/// Bindings 0 .. n-1: storage buffers, and uniform texel buffers where `texelBindings` has the bit.
VkDescriptorSetLayout createStorageSetLayout(Context& context, uint32_t bindings, VkShaderStageFlags stages,
                                             uint32_t texelBindings = 0);
/// Writes each buffer at its binding; the set's `bindings` bindings must each be given once
/// (std::logic_error otherwise: a programming error).
/// Texel bindings get a view each, appended to `views` (which the caller destroys; std::logic_error
/// without it); a view over more texels than the device's maxTexelBufferElements throws
/// DeviceLimitError.
void writeStorageSet(Context& context, VkDescriptorSet set, uint32_t bindings, const std::vector<Binding>& buffers,
                     std::vector<VkBufferView>* views = nullptr);

/// Makes writes of `src` stages visible to reads of `dst` stages (a global memory barrier).
void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess);

/// A layout transition (or a plain dependency when the layouts are equal) of one image's first
/// layer, mip levels [firstLevel, firstLevel + levels).
void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkPipelineStageFlags2 srcStage,
                  VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess,
                  VkImageLayout oldLayout, VkImageLayout newLayout, uint32_t firstLevel = 0, uint32_t levels = 1);

/// Named GPU timestamp scopes. begin()/end() around each pass inside one command buffer; after the
/// submission completed, read() returns the milliseconds of each scope in recording order.
class Timestamps {
public:
    Timestamps(Context& context, uint32_t maxScopes);
    ~Timestamps();
    Timestamps(const Timestamps&) = delete;
    Timestamps& operator=(const Timestamps&) = delete;

    void reset(VkCommandBuffer cmd);
    void begin(VkCommandBuffer cmd, const char* name);
    void end(VkCommandBuffer cmd);
    struct Scope {
        std::string name;
        double milliseconds;
    };
    std::vector<Scope> read();
    /// Whether the device can time compute and graphics work on dao's queue; without it
    /// read() would give 0 ms, so tools time each pass in its own submission instead.
    static bool available(const Context& context);

private:
    Context& context_;
    VkQueryPool pool_ = VK_NULL_HANDLE;
    uint32_t maxScopes_;
    std::vector<std::string> names_;
    bool open_ = false;  ///< a begin() was recorded and its end() not yet
    bool supported_ = false;
    double periodNs_ = 1.0;
};

}  // namespace dao::gpu

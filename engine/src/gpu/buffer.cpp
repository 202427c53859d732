// Buffers with their own allocations, and staging copies for device-local memory.
#include <algorithm>
#include <cstring>
#include <utility>

#include "dao/error.h"
#include "dao/gpu.h"

namespace dao::gpu {

namespace {

// "512 KiB", "37 MiB", "24 GiB". Needs round up and limits round down, so that a need that
// exceeds a limit never reads as fitting it.
std::string bytesText(VkDeviceSize bytes, bool roundUp) {
    const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB"};
    int unit = 0;
    while (unit < 4 && bytes >= (VkDeviceSize(16) << 10)) {
        bytes = (bytes + (roundUp ? 1023 : 0)) >> 10;
        ++unit;
    }
    return std::to_string(bytes) + " " + units[unit];
}
std::string needText(VkDeviceSize bytes) {
    return bytesText(bytes, true);
}
std::string limitText(VkDeviceSize bytes) {
    return bytesText(bytes, false);
}

}  // namespace

Buffer::Buffer(Context& context, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use)
    : context_(&context), size_(size) {
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = size;
    info.usage = usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    checkCreate(vkCreateBuffer(context.device, &info, nullptr, &buffer_), buffer_, "vkCreateBuffer");

    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(context.device, buffer_, &req);
    int type = -1;
    const VkMemoryPropertyFlags hostVisible =
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    switch (use) {
        case MemoryUse::Device:
            type = context.findMemoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
            break;
        case MemoryUse::Upload:
            type = context.findMemoryType(req.memoryTypeBits, hostVisible | VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
            break;
        case MemoryUse::Readback:
            type = context.findMemoryType(req.memoryTypeBits, hostVisible | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
            break;
        case MemoryUse::Staging:
            type = context.findMemoryType(req.memoryTypeBits, hostVisible);
            break;
    }
    if (type < 0) type = context.findMemoryType(req.memoryTypeBits, use == MemoryUse::Device ? 0 : hostVisible);
    if (type < 0) {
        release();
        throw DeviceError("no Vulkan memory type for a buffer of " + std::to_string(size) + " bytes");
    }
    const uint32_t heap = context.memoryProperties.memoryTypes[type].heapIndex;
    const VkDeviceSize heapSize = context.memoryProperties.memoryHeaps[heap].size;
    if (req.size > context.maxAllocationSize ||
        req.size > heapSize - std::min(heapSize, context.heapBytesInUse[heap])) {
        release();
        throw DeviceLimitError("the scene needs a buffer of " + needText(req.size) + ", more than " +
                               context.deviceName() + " can allocate (largest allocation " +
                               limitText(context.maxAllocationSize) + ", memory heap " + std::to_string(heap) + ": " +
                               limitText(heapSize) + ", " + needText(context.heapBytesInUse[heap]) +
                               " already in dao's buffers)");
    }
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = static_cast<uint32_t>(type);
    VkResult r = vkAllocateMemory(context.device, &alloc, nullptr, &memory_);
    if (r != VK_SUCCESS) {
        memory_ = VK_NULL_HANDLE;
        release();
        throw DeviceError("cannot allocate " + needText(req.size) + " of device memory (" + resultName(r) + ")");
    }
    heap_ = heap;
    allocated_ = req.size;
    context.heapBytesInUse[heap] += req.size;
    try {
        check(vkBindBufferMemory(context.device, buffer_, memory_, 0), "vkBindBufferMemory");
        const VkMemoryPropertyFlags flags = context.memoryProperties.memoryTypes[type].propertyFlags;
        if ((flags & hostVisible) == hostVisible)
            check(vkMapMemory(context.device, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_), "vkMapMemory");
    } catch (...) {
        release();
        throw;
    }
}

Buffer::~Buffer() {
    release();
}

Buffer::Buffer(Buffer&& o) noexcept {
    *this = std::move(o);
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
    if (this != &o) {
        release();
        context_ = std::exchange(o.context_, nullptr);
        buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
        memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
        size_ = std::exchange(o.size_, 0);
        allocated_ = std::exchange(o.allocated_, 0);
        heap_ = o.heap_;
        mapped_ = std::exchange(o.mapped_, nullptr);
    }
    return *this;
}

void Buffer::release() {
    if (!context_) return;
    if (buffer_) vkDestroyBuffer(context_->device, buffer_, nullptr);
    if (memory_) {
        vkFreeMemory(context_->device, memory_, nullptr);
        context_->heapBytesInUse[heap_] -= allocated_;
    }
    buffer_ = VK_NULL_HANDLE;
    memory_ = VK_NULL_HANDLE;
    mapped_ = nullptr;
    allocated_ = 0;
    context_ = nullptr;
}

void Buffer::upload(const void* data, VkDeviceSize bytes) {
    if (bytes == 0) return;
    if (bytes > size_) throw DeviceError("upload of " + std::to_string(bytes) + " bytes into a smaller buffer");
    if (mapped_) {
        std::memcpy(mapped_, data, bytes);
        return;
    }
    Buffer staging(*context_, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::Staging);
    std::memcpy(staging.mapped(), data, bytes);
    context_->submitAndWait([&](VkCommandBuffer cmd) {
        VkBufferCopy region{0, 0, bytes};
        vkCmdCopyBuffer(cmd, staging.handle(), buffer_, 1, &region);
        // Later submissions read the data in any stage (compute, vertex, index input).
        memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_MEMORY_READ_BIT);
    });
}

void Buffer::download(void* data, VkDeviceSize bytes) {
    if (bytes == 0) return;
    if (bytes > size_) throw DeviceError("download of more bytes than the buffer holds");
    if (mapped_) {
        VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
        range.memory = memory_;
        range.size = VK_WHOLE_SIZE;
        check(vkInvalidateMappedMemoryRanges(context_->device, 1, &range), "vkInvalidateMappedMemoryRanges");
        std::memcpy(data, mapped_, bytes);
        return;
    }
    Buffer staging(*context_, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Readback);
    context_->submitAndWait([&](VkCommandBuffer cmd) {
        VkBufferCopy region{0, 0, bytes};
        vkCmdCopyBuffer(cmd, buffer_, staging.handle(), 1, &region);
        memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                      VK_ACCESS_2_HOST_READ_BIT);
    });
    staging.download(data, bytes);
}

Buffer storageBuffer(Context& context, VkDeviceSize bytes, MemoryUse use) {
    if (bytes == 0) bytes = 16;
    const VkDeviceSize limit = context.properties.limits.maxStorageBufferRange;
    if (bytes > limit)
        throw DeviceLimitError("a buffer of " + std::to_string(bytes) +
                               " bytes exceeds the device's storage buffer range (" + std::to_string(limit) +
                               " bytes)");
    return Buffer(context, bytes,
                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                      VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT |
                      VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT,
                  use);
}

}  // namespace dao::gpu

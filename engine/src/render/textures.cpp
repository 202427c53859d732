// Base colour textures on the GPU: upload with a blitted mip chain, glTF samplers, one descriptor
// set per texture for the shade pass.
#include <algorithm>
#include <cstring>

#include "dao/error.h"
#include "dao/render.h"

namespace dao {

namespace {

constexpr VkFormat kFormat = VK_FORMAT_R8G8B8A8_SRGB;  // glTF base colour textures are sRGB

// A barrier over mip levels [level, level + levels) of a colour image.
void mipBarrier(VkCommandBuffer cmd, VkImage image, uint32_t level, uint32_t levels, VkPipelineStageFlags2 srcStage,
                VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess,
                VkImageLayout oldLayout, VkImageLayout newLayout) {
    gpu::imageBarrier(cmd, image, VK_IMAGE_ASPECT_COLOR_BIT, srcStage, srcAccess, dstStage, dstAccess, oldLayout,
                      newLayout, level, levels);
}

VkFilter filterOf(TextureFilter f) { return f == TextureFilter::Nearest ? VK_FILTER_NEAREST : VK_FILTER_LINEAR; }

VkSamplerAddressMode wrapOf(TextureWrap w) {
    switch (w) {
        case TextureWrap::ClampToEdge: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
        case TextureWrap::MirroredRepeat: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
        default: return VK_SAMPLER_ADDRESS_MODE_REPEAT;
    }
}

uint32_t mipLevelsOf(uint32_t width, uint32_t height) {
    uint32_t levels = 1;
    while ((std::max(width, height) >> levels) > 0) levels++;
    return levels;
}

}  // namespace

BaseColorTextures::BaseColorTextures(gpu::Context& context, const std::vector<Image>& images,
                                     const std::vector<CageTexture>& textures)
    : context_(context) {
    try {
        // Image 0 and texture 0 are the white texture of surfaces without one; cage image i and
        // cage texture t are i + 1 and t + 1.
        const Image white{"white", 1, 1, {255, 255, 255, 255}};
        std::vector<const Image*> all{&white};
        for (const Image& image : images) all.push_back(&image);
        std::vector<CageTexture> samplers{CageTexture{0, TextureSampler{}}};
        for (const CageTexture& t : textures) {
            if (t.image >= images.size()) throw DeviceError("a texture refers to a missing image");
            samplers.push_back({t.image + 1, t.sampler});
        }
        VkFormatProperties format;
        vkGetPhysicalDeviceFormatProperties(context.physicalDevice, kFormat, &format);
        const VkFormatFeatureFlags need = VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
        if ((format.optimalTilingFeatures & need) != need)
            throw DeviceError("the device cannot sample R8G8B8A8_SRGB images, which textures need");
        const VkFormatFeatureFlags blit = VK_FORMAT_FEATURE_BLIT_SRC_BIT | VK_FORMAT_FEATURE_BLIT_DST_BIT |
                                          VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
        const bool canBlit = (format.optimalTilingFeatures & blit) == blit;
        const uint32_t maxSide = context.properties.limits.maxImageDimension2D;
        // An image gets a mip chain when a texture that samples it uses mipmaps.
        std::vector<bool> mipmapped(all.size(), false);
        for (const CageTexture& t : samplers) mipmapped[t.image] = mipmapped[t.image] || t.sampler.mipmaps;

        VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                                             nullptr};
        VkDescriptorSetLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
        layoutInfo.bindingCount = 1;
        layoutInfo.pBindings = &binding;
        gpu::checkCreate(vkCreateDescriptorSetLayout(context.device, &layoutInfo, nullptr, &setLayout_), setLayout_,
                         "vkCreateDescriptorSetLayout");
        VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(samplers.size())};
        VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        poolInfo.maxSets = uint32_t(samplers.size());
        poolInfo.poolSizeCount = 1;
        poolInfo.pPoolSizes = &size;
        gpu::checkCreate(vkCreateDescriptorPool(context.device, &poolInfo, nullptr, &pool_), pool_, "vkCreateDescriptorPool");

        VkDeviceSize stagingBytes = 0;
        for (const Image* image : all) stagingBytes += image->rgba.size();
        gpu::Buffer staging(context, stagingBytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryUse::Staging);
        VkDeviceSize offset = 0;
        for (size_t i = 0; i < all.size(); ++i) {
            const Image& image = *all[i];
            if (image.width > maxSide || image.height > maxSide)
                throw DeviceError("texture image \"" + image.name + "\" is " + std::to_string(image.width) + "x" +
                                  std::to_string(image.height) + ", larger than the device's maxImageDimension2D (" +
                                  std::to_string(maxSide) + ")");
            std::memcpy(static_cast<uint8_t*>(staging.mapped()) + offset, image.rgba.data(), image.rgba.size());
            offset += image.rgba.size();
            images_.push_back({});
            GpuImage& entry = images_.back();
            entry.levels = canBlit && mipmapped[i] ? mipLevelsOf(image.width, image.height) : 1;
            VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
            info.imageType = VK_IMAGE_TYPE_2D;
            info.format = kFormat;
            info.extent = {image.width, image.height, 1};
            info.mipLevels = entry.levels;
            info.arrayLayers = 1;
            info.samples = VK_SAMPLE_COUNT_1_BIT;
            info.tiling = VK_IMAGE_TILING_OPTIMAL;
            info.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
            info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
            gpu::checkCreate(vkCreateImage(context.device, &info, nullptr, &entry.image), entry.image, "vkCreateImage (texture)");
            VkMemoryRequirements req;
            vkGetImageMemoryRequirements(context.device, entry.image, &req);
            int type = context.findMemoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
            if (type < 0) type = context.findMemoryType(req.memoryTypeBits, 0);
            if (type < 0) throw DeviceError("no Vulkan memory type for a texture image");
            VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
            alloc.allocationSize = req.size;
            alloc.memoryTypeIndex = uint32_t(type);
            gpu::checkCreate(vkAllocateMemory(context.device, &alloc, nullptr, &entry.memory), entry.memory,
                             "vkAllocateMemory (texture)");
            gpu::check(vkBindImageMemory(context.device, entry.image, entry.memory, 0), "vkBindImageMemory (texture)");
            VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
            view.image = entry.image;
            view.viewType = VK_IMAGE_VIEW_TYPE_2D;
            view.format = kFormat;
            view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, entry.levels, 0, 1};
            gpu::checkCreate(vkCreateImageView(context.device, &view, nullptr, &entry.view), entry.view,
                             "vkCreateImageView (texture)");
        }
        for (const CageTexture& t : samplers) {
            const TextureSampler& s = t.sampler;
            const GpuImage& image = images_[t.image];
            sets_.push_back({});
            Sampled& entry = sets_.back();
            VkSamplerCreateInfo sampler{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
            sampler.magFilter = filterOf(s.magFilter);
            sampler.minFilter = filterOf(s.minFilter);
            sampler.mipmapMode = s.mipFilter == TextureFilter::Nearest ? VK_SAMPLER_MIPMAP_MODE_NEAREST
                                                                       : VK_SAMPLER_MIPMAP_MODE_LINEAR;
            sampler.addressModeU = wrapOf(s.wrapS);
            sampler.addressModeV = wrapOf(s.wrapT);
            sampler.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
            sampler.maxLod = s.mipmaps ? float(image.levels - 1) : 0.0f;
            gpu::checkCreate(vkCreateSampler(context.device, &sampler, nullptr, &entry.sampler), entry.sampler,
                             "vkCreateSampler");
            VkDescriptorSetAllocateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
            setInfo.descriptorPool = pool_;
            setInfo.descriptorSetCount = 1;
            setInfo.pSetLayouts = &setLayout_;
            gpu::check(vkAllocateDescriptorSets(context.device, &setInfo, &entry.set), "vkAllocateDescriptorSets (texture)");
            VkDescriptorImageInfo imageInfo{entry.sampler, image.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
            VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
            write.dstSet = entry.set;
            write.descriptorCount = 1;
            write.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
            write.pImageInfo = &imageInfo;
            vkUpdateDescriptorSets(context.device, 1, &write, 0, nullptr);
        }

        context.submitAndWait([&](VkCommandBuffer cmd) {
            VkDeviceSize at = 0;
            for (size_t i = 0; i < all.size(); ++i) {
                const GpuImage& e = images_[i];
                const int32_t w = int32_t(all[i]->width), h = int32_t(all[i]->height);
                mipBarrier(cmd, e.image, 0, e.levels, VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE,
                           VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                           VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
                VkBufferImageCopy region{};
                region.bufferOffset = at;
                region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
                region.imageExtent = {uint32_t(w), uint32_t(h), 1};
                vkCmdCopyBufferToImage(cmd, staging.handle(), e.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
                at += all[i]->rgba.size();
                // Level l - 1 (transfer destination until now) becomes the source of level l.
                for (uint32_t l = 1; l < e.levels; ++l) {
                    mipBarrier(cmd, e.image, l - 1, 1, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                               VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                               VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
                    VkImageBlit b{};
                    b.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, l - 1, 0, 1};
                    b.srcOffsets[1] = {std::max(w >> (l - 1), 1), std::max(h >> (l - 1), 1), 1};
                    b.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, l, 0, 1};
                    b.dstOffsets[1] = {std::max(w >> l, 1), std::max(h >> l, 1), 1};
                    vkCmdBlitImage(cmd, e.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, e.image,
                                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &b, VK_FILTER_LINEAR);
                }
                if (e.levels > 1)
                    mipBarrier(cmd, e.image, 0, e.levels - 1, VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                               VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
                               VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
                mipBarrier(cmd, e.image, e.levels - 1, 1, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT,
                           VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                           VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                           VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
            }
        });
    } catch (...) {
        destroy();
        throw;
    }
}

BaseColorTextures::~BaseColorTextures() {
    destroy();
}

void BaseColorTextures::destroy() {
    for (const Sampled& e : sets_)
        if (e.sampler) vkDestroySampler(context_.device, e.sampler, nullptr);
    sets_.clear();
    for (const GpuImage& e : images_) {
        if (e.view) vkDestroyImageView(context_.device, e.view, nullptr);
        if (e.image) vkDestroyImage(context_.device, e.image, nullptr);
        if (e.memory) vkFreeMemory(context_.device, e.memory, nullptr);
    }
    images_.clear();
    if (pool_) vkDestroyDescriptorPool(context_.device, pool_, nullptr);  // frees the sets
    if (setLayout_) vkDestroyDescriptorSetLayout(context_.device, setLayout_, nullptr);
    pool_ = VK_NULL_HANDLE;
    setLayout_ = VK_NULL_HANDLE;
}

VkDescriptorSet BaseColorTextures::set(int texture) const {
    const size_t i = texture < 0 ? 0 : size_t(texture) + 1;
    return i < sets_.size() ? sets_[i].set : sets_[0].set;
}

}  // namespace dao

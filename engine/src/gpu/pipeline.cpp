// Shader modules, storage-buffer descriptor sets, compute pipelines and barriers.
#include "dao/error.h"
#include "dao/gpu.h"

#include <stdexcept>
#include "shared.h"

namespace dao::gpu {

VkShaderModule createShaderModule(Context& context, const uint32_t* spirv, size_t bytes) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = bytes;
    info.pCode = spirv;
    VkShaderModule module = VK_NULL_HANDLE;
    checkCreate(vkCreateShaderModule(context.device, &info, nullptr, &module), module, "vkCreateShaderModule");
    return module;
}

VkDescriptorSetLayout createStorageSetLayout(Context& context, uint32_t bindings, VkShaderStageFlags stages) {
    std::vector<VkDescriptorSetLayoutBinding> b(bindings);
    for (uint32_t i = 0; i < bindings; ++i) {
        b[i].binding = i;
        b[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        b[i].descriptorCount = 1;
        b[i].stageFlags = stages;
    }
    VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    info.bindingCount = bindings;
    info.pBindings = b.data();
    VkDescriptorSetLayout layout = VK_NULL_HANDLE;
    checkCreate(vkCreateDescriptorSetLayout(context.device, &info, nullptr, &layout), layout, "vkCreateDescriptorSetLayout");
    return layout;
}

void writeStorageSet(Context& context, VkDescriptorSet set, uint32_t bindings, const std::vector<Binding>& buffers) {
    // Every binding 0 .. n-1 exactly once (a pass that forgets one would read garbage).
    if (buffers.size() != bindings) throw std::logic_error("a descriptor set's bindings must be 0 .. n-1, each once");
    std::vector<bool> given(buffers.size(), false);
    for (const Binding& b : buffers) {
        if (b.binding >= given.size() || given[b.binding] || !b.buffer)
            throw std::logic_error("a descriptor set's bindings must be 0 .. n-1, each once");
        given[b.binding] = true;
    }
    std::vector<VkDescriptorBufferInfo> infos(buffers.size());
    std::vector<VkWriteDescriptorSet> writes(buffers.size());
    for (size_t i = 0; i < buffers.size(); ++i) {
        infos[i] = {buffers[i].buffer->handle(), 0, VK_WHOLE_SIZE};
        writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[i].dstSet = set;
        writes[i].dstBinding = buffers[i].binding;
        writes[i].descriptorCount = 1;
        writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        writes[i].pBufferInfo = &infos[i];
    }
    vkUpdateDescriptorSets(context.device, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
}

ComputePipeline::ComputePipeline(Context& context, const uint32_t* spirv, size_t spirvBytes, uint32_t bindings,
                                 uint32_t pushBytes_)
    : pushBytes(pushBytes_), context_(context) {
    try {
        create(spirv, spirvBytes, bindings);
    } catch (...) {
        destroy();  // what was created before the failure
        throw;
    }
}

void ComputePipeline::create(const uint32_t* spirv, size_t spirvBytes, uint32_t bindings) {
    Context& context = context_;
    bindings_ = bindings;
    setLayout = createStorageSetLayout(context, bindings, VK_SHADER_STAGE_COMPUTE_BIT);
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes};
    VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layoutInfo.setLayoutCount = 1;
    layoutInfo.pSetLayouts = &setLayout;
    layoutInfo.pushConstantRangeCount = pushBytes ? 1 : 0;
    layoutInfo.pPushConstantRanges = &range;
    checkCreate(vkCreatePipelineLayout(context.device, &layoutInfo, nullptr, &layout), layout, "vkCreatePipelineLayout");

    VkShaderModule module = createShaderModule(context, spirv, spirvBytes);
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    info.stage.module = module;
    info.stage.pName = "main";
    info.layout = layout;
    VkResult r = vkCreateComputePipelines(context.device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline);
    vkDestroyShaderModule(context.device, module, nullptr);
    checkCreate(r, pipeline, "vkCreateComputePipelines");
}

ComputePipeline::~ComputePipeline() {
    destroy();
}

void ComputePipeline::destroy() {
    if (!sets_.empty())
        vkFreeDescriptorSets(context_.device, context_.descriptorPool, static_cast<uint32_t>(sets_.size()),
                             sets_.data());
    vkDestroyPipeline(context_.device, pipeline, nullptr);
    vkDestroyPipelineLayout(context_.device, layout, nullptr);
    vkDestroyDescriptorSetLayout(context_.device, setLayout, nullptr);
}

VkDescriptorSet ComputePipeline::makeSet(const std::vector<Binding>& buffers) {
    VkDescriptorSet set = context_.allocateDescriptorSet(setLayout);
    sets_.push_back(set);
    writeStorageSet(context_, set, bindings_, buffers);
    return set;
}

void ComputePipeline::dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, uint32_t count) {
    if (count == 0) return;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &set, 0, nullptr);
    if (pushBytes) vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes, push);
    const GroupGrid grid = groupGrid(context_.properties.limits, count);
    vkCmdDispatch(cmd, grid.x, grid.y, 1);
}

GroupGrid groupGrid(const VkPhysicalDeviceLimits& limits, uint32_t count) {
    const uint64_t groups = (uint64_t(count) + DAO_GROUP_SIZE - 1) / DAO_GROUP_SIZE;
    const uint64_t maxX = limits.maxComputeWorkGroupCount[0], maxY = limits.maxComputeWorkGroupCount[1];
    if (groups == 0) return {0, 1};
    const uint64_t rows = (groups + maxX - 1) / maxX;
    if (rows > maxY)
        throw DeviceLimitError("a compute pass over " + std::to_string(count) + " items needs " +
                               std::to_string(groups) + " workgroups, more than the device allows (" +
                               std::to_string(maxX) + " x " + std::to_string(maxY) + ")");
    // Spread the groups evenly over the rows; the shaders skip the few past `count`.
    return {uint32_t((groups + rows - 1) / rows), uint32_t(rows)};
}

void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                   VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
    VkMemoryBarrier2 barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    barrier.srcStageMask = srcStage;
    barrier.srcAccessMask = srcAccess;
    barrier.dstStageMask = dstStage;
    barrier.dstAccessMask = dstAccess;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &barrier;
    vkCmdPipelineBarrier2(cmd, &dep);
}

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkPipelineStageFlags2 srcStage,
                  VkAccessFlags2 srcAccess, VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess,
                  VkImageLayout oldLayout, VkImageLayout newLayout, uint32_t firstLevel, uint32_t levels) {
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = srcStage;
    b.srcAccessMask = srcAccess;
    b.dstStageMask = dstStage;
    b.dstAccessMask = dstAccess;
    b.oldLayout = oldLayout;
    b.newLayout = newLayout;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {aspect, firstLevel, levels, 0, 1};
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = 1;
    dep.pImageMemoryBarriers = &b;
    vkCmdPipelineBarrier2(cmd, &dep);
}

}  // namespace dao::gpu

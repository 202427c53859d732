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

VkPipeline createGraphicsPipeline(Context& context, const GraphicsPipelineDesc& desc) {
    VkShaderModule modules[2] = {createShaderModule(context, desc.vertex, desc.vertexBytes), VK_NULL_HANDLE};
    const auto release = [&] {
        for (VkShaderModule m : modules) vkDestroyShaderModule(context.device, m, nullptr);
    };
    try {
        if (desc.fragment) modules[1] = createShaderModule(context, desc.fragment, desc.fragmentBytes);
    } catch (...) {
        release();
        throw;
    }
    VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                                 {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = modules[0];
    stages[0].pName = "main";
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = modules[1];
    stages[1].pName = "main";

    VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = desc.cullMode;
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth.depthTestEnable = VK_TRUE;
    depth.depthWriteEnable = VK_TRUE;
    depth.depthCompareOp = VK_COMPARE_OP_LESS;
    const bool color = desc.colorFormat != VK_FORMAT_UNDEFINED;
    VkPipelineColorBlendAttachmentState blendAttachment{};
    blendAttachment.colorWriteMask =
        VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
    VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = color ? 1 : 0;
    blend.pAttachments = &blendAttachment;
    VkDynamicState dynamics[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = 2;
    dynamic.pDynamicStates = dynamics;

    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = color ? 1 : 0;
    rendering.pColorAttachmentFormats = &desc.colorFormat;
    rendering.depthAttachmentFormat = desc.depthFormat;

    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.pNext = &rendering;
    info.stageCount = desc.fragment ? 2 : 1;
    info.pStages = stages;
    info.pVertexInputState = &vertexInput;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depth;
    info.pColorBlendState = &blend;
    info.pDynamicState = &dynamic;
    info.layout = desc.layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    const VkResult r = vkCreateGraphicsPipelines(context.device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline);
    release();
    checkCreate(r, pipeline, "vkCreateGraphicsPipelines");
    return pipeline;
}

VkDescriptorSetLayout createStorageSetLayout(Context& context, uint32_t bindings, VkShaderStageFlags stages,
                                             uint32_t texelBindings) {
    std::vector<VkDescriptorSetLayoutBinding> b(bindings);
    for (uint32_t i = 0; i < bindings; ++i) {
        b[i].binding = i;
        b[i].descriptorType = (texelBindings >> i) & 1u ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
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

namespace {

VkDeviceSize texelBytes(VkFormat format) {
    switch (format) {
        case VK_FORMAT_R32G32B32A32_SFLOAT:
        case VK_FORMAT_R32G32B32A32_UINT: return 16;
        case VK_FORMAT_R32G32_UINT: return 8;
        case VK_FORMAT_R32_UINT: return 4;
        default: throw std::logic_error("a texel binding's format must be RGBA32 float or uint, RG32 or R32 uint");
    }
}

}  // namespace

void writeStorageSet(Context& context, VkDescriptorSet set, uint32_t bindings, const std::vector<Binding>& buffers,
                     std::vector<VkBufferView>* views) {
    // Every binding 0 .. n-1 exactly once (a pass that forgets one would read garbage).
    if (buffers.size() != bindings) throw std::logic_error("a descriptor set's bindings must be 0 .. n-1, each once");
    std::vector<bool> given(buffers.size(), false);
    for (const Binding& b : buffers) {
        if (b.binding >= given.size() || given[b.binding] || !b.buffer)
            throw std::logic_error("a descriptor set's bindings must be 0 .. n-1, each once");
        given[b.binding] = true;
    }
    std::vector<VkDescriptorBufferInfo> infos(buffers.size());
    std::vector<VkBufferView> texels(buffers.size(), VK_NULL_HANDLE);
    std::vector<VkWriteDescriptorSet> writes(buffers.size());
    for (size_t i = 0; i < buffers.size(); ++i) {
        const Binding& b = buffers[i];
        writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        writes[i].dstSet = set;
        writes[i].dstBinding = b.binding;
        writes[i].descriptorCount = 1;
        if (b.texelFormat == VK_FORMAT_UNDEFINED) {
            infos[i] = {b.buffer->handle(), 0, VK_WHOLE_SIZE};
            writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
            writes[i].pBufferInfo = &infos[i];
            continue;
        }
        if (!views) throw std::logic_error("a texel binding needs somewhere to keep its view");
        const VkDeviceSize count = b.buffer->size() / texelBytes(b.texelFormat);
        if (count > context.properties.limits.maxTexelBufferElements)
            throw DeviceLimitError("a buffer of " + std::to_string(count) + " texels exceeds the device's texel buffer limit (" +
                                   std::to_string(context.properties.limits.maxTexelBufferElements) + " texels)");
        VkBufferViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
        viewInfo.buffer = b.buffer->handle();
        viewInfo.format = b.texelFormat;
        viewInfo.range = count * texelBytes(b.texelFormat);
        VkBufferView view = VK_NULL_HANDLE;
        checkCreate(vkCreateBufferView(context.device, &viewInfo, nullptr, &view), view, "vkCreateBufferView");
        views->push_back(view);
        texels[i] = view;
        writes[i].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
        writes[i].pTexelBufferView = &texels[i];
    }
    vkUpdateDescriptorSets(context.device, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
}

ComputePipeline::ComputePipeline(Context& context, const uint32_t* spirv, size_t spirvBytes, uint32_t bindings,
                                 uint32_t pushBytes_, const std::vector<uint32_t>& specialization, uint32_t texelBindings)
    : pushBytes(pushBytes_), context_(context), texelBindings_(texelBindings) {
    try {
        create(spirv, spirvBytes, bindings, specialization);
    } catch (...) {
        destroy();  // what was created before the failure
        throw;
    }
}

void ComputePipeline::create(const uint32_t* spirv, size_t spirvBytes, uint32_t bindings,
                             const std::vector<uint32_t>& specialization) {
    Context& context = context_;
    bindings_ = bindings;
    setLayout = createStorageSetLayout(context, bindings, VK_SHADER_STAGE_COMPUTE_BIT, texelBindings_);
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
    std::vector<VkSpecializationMapEntry> entries(specialization.size());
    for (uint32_t i = 0; i < entries.size(); ++i) entries[i] = {i, i * uint32_t(sizeof(uint32_t)), sizeof(uint32_t)};
    VkSpecializationInfo constants{uint32_t(entries.size()), entries.data(), specialization.size() * sizeof(uint32_t),
                                   specialization.data()};
    if (!specialization.empty()) info.stage.pSpecializationInfo = &constants;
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
    for (VkBufferView view : views_) vkDestroyBufferView(context_.device, view, nullptr);
    vkDestroyPipeline(context_.device, pipeline, nullptr);
    vkDestroyPipelineLayout(context_.device, layout, nullptr);
    vkDestroyDescriptorSetLayout(context_.device, setLayout, nullptr);
}

VkDescriptorSet ComputePipeline::makeSet(const std::vector<Binding>& buffers) {
    VkDescriptorSet set = context_.allocateDescriptorSet(setLayout);
    sets_.push_back(set);
    for (const Binding& b : buffers) {
        if (b.binding >= 32) throw std::logic_error("a descriptor set's bindings must be 0 .. n-1, each once");
        if (((texelBindings_ >> b.binding) & 1u) != (b.texelFormat != VK_FORMAT_UNDEFINED ? 1u : 0u))
            throw std::logic_error("a texel binding must have a texel format, and only a texel binding");
    }
    writeStorageSet(context_, set, bindings_, buffers, &views_);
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

// Shade pass: shaders/shade.vert + shade.frag, drawing the refined surface with vertex pulling.
#include "dao/render.h"
#include "shade_frag.h"
#include "shade_vert.h"

namespace dao {

ShadePass::ShadePass(gpu::Context& context, const gpu::Buffer& surfacePoints, const gpu::Buffer& positions,
                     const gpu::Buffer& disks, const gpu::Buffer& occlusion, const gpu::Buffer& clusters,
                     const gpu::Buffer& surfaceTriangles, std::vector<SurfaceDraw> draws, const BaseColorTextures& textures)
    : context_(context), textures_(textures), indexBuffer_(surfaceTriangles.handle()), draws_(std::move(draws)) {
    try {
        setLayout_ = gpu::createStorageSetLayout(context, DAO_SHADE_BINDINGS, VK_SHADER_STAGE_VERTEX_BIT);
        const VkDescriptorSetLayout sets[2] = {setLayout_, textures.setLayout()};  // set DAO_SHADE_TEXTURE_SET = 1
        VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                                  sizeof(shader::ShadePush)};
        VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
        layoutInfo.setLayoutCount = 2;
        layoutInfo.pSetLayouts = sets;
        layoutInfo.pushConstantRangeCount = 1;
        layoutInfo.pPushConstantRanges = &range;
        gpu::checkCreate(vkCreatePipelineLayout(context.device, &layoutInfo, nullptr, &layout_), layout_, "vkCreatePipelineLayout");

        VkShaderModule vert = gpu::createShaderModule(context, shade_vert_spv, sizeof(shade_vert_spv));
        VkShaderModule frag = VK_NULL_HANDLE;
        try {
            frag = gpu::createShaderModule(context, shade_frag_spv, sizeof(shade_frag_spv));
        } catch (...) {
            vkDestroyShaderModule(context.device, vert, nullptr);
            throw;
        }
        VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                                     {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
        stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
        stages[0].module = vert;
        stages[0].pName = "main";
        stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
        stages[1].module = frag;
        stages[1].pName = "main";

        VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
        VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
        assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
        VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
        viewport.viewportCount = 1;
        viewport.scissorCount = 1;
        VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
        raster.polygonMode = VK_POLYGON_MODE_FILL;
        raster.cullMode = VK_CULL_MODE_NONE;  // open sheets (ground, capes) are seen from both sides
        raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
        raster.lineWidth = 1.0f;
        VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
        multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
        VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
        depth.depthTestEnable = VK_TRUE;
        depth.depthWriteEnable = VK_TRUE;
        depth.depthCompareOp = VK_COMPARE_OP_LESS;
        VkPipelineColorBlendAttachmentState blendAttachment{};
        blendAttachment.colorWriteMask =
            VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
        VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
        blend.attachmentCount = 1;
        blend.pAttachments = &blendAttachment;
        VkDynamicState dynamics[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
        VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
        dynamic.dynamicStateCount = 2;
        dynamic.pDynamicStates = dynamics;

        VkFormat colorFormat = OffscreenTarget::colorFormat;
        VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
        rendering.colorAttachmentCount = 1;
        rendering.pColorAttachmentFormats = &colorFormat;
        rendering.depthAttachmentFormat = OffscreenTarget::depthFormat;

        VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
        info.pNext = &rendering;
        info.stageCount = 2;
        info.pStages = stages;
        info.pVertexInputState = &vertexInput;
        info.pInputAssemblyState = &assembly;
        info.pViewportState = &viewport;
        info.pRasterizationState = &raster;
        info.pMultisampleState = &multisample;
        info.pDepthStencilState = &depth;
        info.pColorBlendState = &blend;
        info.pDynamicState = &dynamic;
        info.layout = layout_;
        VkResult r = vkCreateGraphicsPipelines(context.device, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline_);
        vkDestroyShaderModule(context.device, vert, nullptr);
        vkDestroyShaderModule(context.device, frag, nullptr);
        gpu::checkCreate(r, pipeline_, "vkCreateGraphicsPipelines");

        set_ = context.allocateDescriptorSet(setLayout_);
        gpu::writeStorageSet(context, set_, DAO_SHADE_BINDINGS,
                             {{DAO_SHADE_SURFACE, &surfacePoints}, {DAO_SHADE_POSITIONS, &positions}, {DAO_SHADE_DISKS, &disks},
                              {DAO_SHADE_OCCLUSION, &occlusion}, {DAO_SHADE_CLUSTERS, &clusters}});
    } catch (...) {
        destroy();  // what was created before the failure
        throw;
    }
}

ShadePass::~ShadePass() {
    destroy();
}

void ShadePass::destroy() {
    if (set_) vkFreeDescriptorSets(context_.device, context_.descriptorPool, 1, &set_);
    vkDestroyPipeline(context_.device, pipeline_, nullptr);
    vkDestroyPipelineLayout(context_.device, layout_, nullptr);
    vkDestroyDescriptorSetLayout(context_.device, setLayout_, nullptr);
}

void ShadePass::record(VkCommandBuffer cmd, const shader::ShadePush& push, bool textured) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline_);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                       sizeof(shader::ShadePush), &push);
    vkCmdBindIndexBuffer(cmd, indexBuffer_, 0, VK_INDEX_TYPE_UINT32);
    for (const SurfaceDraw& draw : draws_) {
        const VkDescriptorSet set = textures_.set(textured ? draw.texture : -1);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 1, 1, &set, 0, nullptr);
        vkCmdDrawIndexed(cmd, draw.indexCount, 1, draw.firstIndex, 0, 0);
    }
}

}  // namespace dao

// Shade pass: shaders/shade.vert + shade.frag, drawing the refined surface with vertex pulling.
#include "dao/render.h"
#include "shade_frag.h"
#include "shade_frag_indirect.h"
#include "shade_vert.h"
#include "shade_vert_indirect.h"

namespace dao {

ShadePass::ShadePass(gpu::Context& context, const gpu::Buffer& surfacePoints, const gpu::Buffer& positions,
                     const gpu::Buffer& disks, const gpu::Buffer& occlusion, const gpu::Buffer& clusters,
                     const gpu::Buffer& indirect, const gpu::Buffer& surfaceTriangles, std::vector<SurfaceDraw> draws, const BaseColorTextures& textures)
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

        prepare(false);

        set_ = context.allocateDescriptorSet(setLayout_);
        gpu::writeStorageSet(context, set_, DAO_SHADE_BINDINGS,
                             {{DAO_SHADE_SURFACE, &surfacePoints}, {DAO_SHADE_POSITIONS, &positions}, {DAO_SHADE_DISKS, &disks},
                              {DAO_SHADE_OCCLUSION, &occlusion}, {DAO_SHADE_CLUSTERS, &clusters},
                              {DAO_SHADE_INDIRECT, &indirect}});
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
    for (auto& pair : pipelines_)
        for (VkPipeline p : pair) vkDestroyPipeline(context_.device, p, nullptr);
    vkDestroyPipelineLayout(context_.device, layout_, nullptr);
    vkDestroyDescriptorSetLayout(context_.device, setLayout_, nullptr);
}

void ShadePass::prepare(bool indirect) {
    VkPipeline(&pair)[2] = pipelines_[indirect ? 1 : 0];
    if (pair[0] && pair[1]) return;
    gpu::GraphicsPipelineDesc desc;
    desc.vertex = indirect ? shade_vert_indirect_spv : shade_vert_spv;
    desc.vertexBytes = indirect ? sizeof(shade_vert_indirect_spv) : sizeof(shade_vert_spv);
    desc.fragment = indirect ? shade_frag_indirect_spv : shade_frag_spv;
    desc.fragmentBytes = indirect ? sizeof(shade_frag_indirect_spv) : sizeof(shade_frag_spv);
    desc.layout = layout_;
    desc.colorFormat = OffscreenTarget::colorFormat;
    desc.depthFormat = OffscreenTarget::depthFormat;
    if (!pair[0]) pair[0] = gpu::createGraphicsPipeline(context_, desc);
    desc.cullMode = VK_CULL_MODE_BACK_BIT;
    if (!pair[1]) pair[1] = gpu::createGraphicsPipeline(context_, desc);
}

void ShadePass::record(VkCommandBuffer cmd, const shader::ShadePush& push, bool textured) {
    prepare(push.indirect != 0u);
    const VkPipeline(&pair)[2] = pipelines_[push.indirect != 0u ? 1 : 0];
    // (Pipelines share the layout, so the sets and push constants stay bound across a switch.)
    VkPipeline bound = pair[0];
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, bound);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 0, 1, &set_, 0, nullptr);
    vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                       sizeof(shader::ShadePush), &push);
    vkCmdBindIndexBuffer(cmd, indexBuffer_, 0, VK_INDEX_TYPE_UINT32);
    for (const SurfaceDraw& draw : draws_) {
        const VkPipeline pipeline = pair[draw.cullBackFaces ? 1 : 0];
        if (pipeline != bound) vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, bound = pipeline);
        const VkDescriptorSet set = textures_.set(textured ? draw.texture : -1);
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_, 1, 1, &set, 0, nullptr);
        vkCmdDrawIndexed(cmd, draw.indexCount, 1, draw.firstIndex, 0, 0);
    }
}

}  // namespace dao

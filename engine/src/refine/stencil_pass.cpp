// Refine pass: shaders/stencil.comp.
#include "dao/passes.h"
#include "stencil_comp.h"

namespace dao {

StencilPass::StencilPass(gpu::Context& context, const gpu::Buffer& skinned, const gpu::Buffer& ranges,
                         const gpu::Buffer& sources, const gpu::Buffer& weights, const gpu::Buffer& refined,
                         uint32_t refinedCount)
    : pipeline_(context, stencil_comp_spv, sizeof(stencil_comp_spv), DAO_STENCIL_BINDINGS, sizeof(shader::StencilPush), {},
                ((1u << DAO_STENCIL_BINDINGS) - 1u) & ~(1u << DAO_STENCIL_REFINED)),  // every input a texel view
      set_(pipeline_.makeSet({{DAO_STENCIL_SKINNED, &skinned, VK_FORMAT_R32G32B32A32_SFLOAT},
                              {DAO_STENCIL_RANGES, &ranges, VK_FORMAT_R32G32_UINT},
                              {DAO_STENCIL_SOURCES, &sources, VK_FORMAT_R32_UINT},
                              {DAO_STENCIL_WEIGHTS, &weights, VK_FORMAT_R32_UINT},  // the float bits
                              {DAO_STENCIL_REFINED, &refined}})) {
    push_.refinedCount = refinedCount;
}

void StencilPass::record(VkCommandBuffer cmd) { pipeline_.dispatch(cmd, set_, &push_, push_.refinedCount); }

}  // namespace dao

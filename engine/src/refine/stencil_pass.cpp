// Refine pass: shaders/stencil.comp.
#include "dao/passes.h"
#include "stencil_comp.h"

namespace dao {

StencilPass::StencilPass(gpu::Context& context, const gpu::Buffer& skinned, const gpu::Buffer& ranges,
                         const gpu::Buffer& sources, const gpu::Buffer& weights, const gpu::Buffer& refined,
                         uint32_t refinedCount)
    : pipeline_(context, stencil_comp_spv, sizeof(stencil_comp_spv), DAO_STENCIL_BINDINGS, sizeof(shader::StencilPush)),
      set_(pipeline_.makeSet({{DAO_STENCIL_SKINNED, &skinned}, {DAO_STENCIL_RANGES, &ranges}, {DAO_STENCIL_SOURCES, &sources},
                              {DAO_STENCIL_WEIGHTS, &weights}, {DAO_STENCIL_REFINED, &refined}})) {
    push_.refinedCount = refinedCount;
}

void StencilPass::record(VkCommandBuffer cmd) { pipeline_.dispatch(cmd, set_, &push_, push_.refinedCount); }

}  // namespace dao

// Carry pass: shaders/carry.comp.
#include "dao/passes.h"
#include "carry_comp.h"

namespace dao {

CarryPass::CarryPass(gpu::Context& context, const gpu::Buffer& pass1, const gpu::Buffer& final,
                     const gpu::Buffer& carried, const gpu::Buffer& ranges, const gpu::Buffer& sources,
                     const gpu::Buffer& weights, uint32_t carriedCount)
    : pipeline_(context, carry_comp_spv, sizeof(carry_comp_spv), 5, sizeof(shader::CarryPush)),
      pass1Set_(pipeline_.makeSet({&pass1, &carried, &ranges, &sources, &weights})),
      finalSet_(pipeline_.makeSet({&final, &carried, &ranges, &sources, &weights})) {
    push_.carriedCount = carriedCount;
}

void CarryPass::record(VkCommandBuffer cmd, bool final) {
    if (push_.carriedCount == 0) return;
    pipeline_.dispatch(cmd, final ? finalSet_ : pass1Set_, &push_, push_.carriedCount);
}

}  // namespace dao

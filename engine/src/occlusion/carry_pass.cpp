// Carry pass: shaders/carry.comp.
#include "dao/passes.h"
#include "carry_comp.h"

namespace dao {

CarryPass::CarryPass(gpu::Context& context, const gpu::Buffer& pass1, const gpu::Buffer& final,
                     const gpu::Buffer& carried, const gpu::Buffer& ranges, const gpu::Buffer& sources,
                     const gpu::Buffer& weights, const gpu::Buffer& refineList, uint32_t carriedCount)
    : pipeline_(context, carry_comp_spv, sizeof(carry_comp_spv), 6, sizeof(shader::CarryPush)),
      pass1Set_(pipeline_.makeSet({&pass1, &carried, &ranges, &sources, &weights, &refineList})),
      finalSet_(pipeline_.makeSet({&final, &carried, &ranges, &sources, &weights, &refineList})) {
    push_.carriedCount = carriedCount;
}

void CarryPass::record(VkCommandBuffer cmd, bool final, bool collect, float tolerance) {
    if (push_.carriedCount == 0) return;
    shader::CarryPush push = push_;
    push.collect = collect ? 1u : 0u;
    push.tolerance = tolerance;
    pipeline_.dispatch(cmd, final ? finalSet_ : pass1Set_, &push, push.carriedCount);
}

}  // namespace dao

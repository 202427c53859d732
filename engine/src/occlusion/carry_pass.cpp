// Carry pass: shaders/carry.comp.
#include "dao/passes.h"
#include "carry_comp.h"

namespace dao {

CarryPass::CarryPass(gpu::Context& context, const gpu::Buffer& pass1, const gpu::Buffer& final,
                     const gpu::Buffer& carried, const gpu::Buffer& ranges, const gpu::Buffer& sources,
                     const gpu::Buffer& weights, const gpu::Buffer& refineList, uint32_t carriedCount)
    : pipeline_(context, carry_comp_spv, sizeof(carry_comp_spv), DAO_CARRY_BINDINGS, sizeof(shader::CarryPush)),
      pass1Set_(pipeline_.makeSet({{DAO_CARRY_RESULTS, &pass1}, {DAO_CARRY_CARRIED, &carried}, {DAO_CARRY_RANGES, &ranges},
                                   {DAO_CARRY_SOURCES, &sources}, {DAO_CARRY_WEIGHTS, &weights},
                                   {DAO_CARRY_REFINE_LIST, &refineList}})),
      finalSet_(pipeline_.makeSet({{DAO_CARRY_RESULTS, &final}, {DAO_CARRY_CARRIED, &carried}, {DAO_CARRY_RANGES, &ranges},
                                   {DAO_CARRY_SOURCES, &sources}, {DAO_CARRY_WEIGHTS, &weights},
                                   {DAO_CARRY_REFINE_LIST, &refineList}})) {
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

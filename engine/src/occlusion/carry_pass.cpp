// Carry pass: shaders/carry.comp.
#include <stdexcept>

#include "dao/passes.h"
#include "carry_comp.h"

namespace dao {

namespace {

VkDescriptorSet carrySet(gpu::ComputePipeline& pipeline, const gpu::Buffer& results, const gpu::Buffer& carried,
                         const gpu::Buffer& ranges, const gpu::Buffer& sources, const gpu::Buffer& weights,
                         const gpu::Buffer& refineList, const gpu::Buffer& evaluations, const gpu::Buffer& refineKeys) {
    return pipeline.makeSet({{DAO_CARRY_RESULTS, &results},
                             {DAO_CARRY_RESULT_TEXELS, &results, VK_FORMAT_R32G32B32A32_SFLOAT},
                             {DAO_CARRY_CARRIED, &carried, VK_FORMAT_R32_UINT},
                             {DAO_CARRY_RANGES, &ranges, VK_FORMAT_R32G32_UINT},
                             {DAO_CARRY_SOURCES, &sources, VK_FORMAT_R32_UINT},
                             {DAO_CARRY_WEIGHTS, &weights, VK_FORMAT_R32_UINT},  // the float bits
                             {DAO_CARRY_REFINE_LIST, &refineList},
                             {DAO_CARRY_EVALUATIONS, &evaluations, VK_FORMAT_R32_UINT},
                             {DAO_CARRY_REFINE_KEYS, &refineKeys}});
}

}  // namespace

CarryPass::CarryPass(gpu::Context& context, const gpu::Buffer& pass1, const gpu::Buffer& final, const gpu::Buffer& indirect,
                     const gpu::Buffer& carried, const gpu::Buffer& ranges, const gpu::Buffer& sources,
                     const gpu::Buffer& weights, const gpu::Buffer& refineList, const gpu::Buffer& evaluations,
                     const gpu::Buffer& refineKeys, uint32_t carriedCount)
    : pipeline_(context, carry_comp_spv, sizeof(carry_comp_spv), DAO_CARRY_BINDINGS, sizeof(shader::CarryPush), {},
                (1u << DAO_CARRY_RESULT_TEXELS) | (1u << DAO_CARRY_CARRIED) | (1u << DAO_CARRY_RANGES) |
                    (1u << DAO_CARRY_SOURCES) | (1u << DAO_CARRY_WEIGHTS) | (1u << DAO_CARRY_EVALUATIONS)),
      pass1Set_(carrySet(pipeline_, pass1, carried, ranges, sources, weights, refineList, evaluations, refineKeys)),
      finalSet_(carrySet(pipeline_, final, carried, ranges, sources, weights, refineList, evaluations, refineKeys)),
      indirectSet_(carrySet(pipeline_, indirect, carried, ranges, sources, weights, refineList, evaluations, refineKeys)) {
    push_.carriedCount = carriedCount;
}

void CarryPass::record(VkCommandBuffer cmd, Target target, bool collect, float tolerance) {
    if (push_.carriedCount == 0) return;
    if (collect && !(tolerance >= 0.0f)) throw std::logic_error("CarryPass: the tolerance must be >= 0 (see carryTolerance)");
    shader::CarryPush push = push_;
    push.collect = collect ? 1u : 0u;
    push.tolerance = tolerance;
    push.plain = target == Target::Indirect ? 1u : 0u;
    const VkDescriptorSet set = target == Target::Pass1 ? pass1Set_ : target == Target::Final ? finalSet_ : indirectSet_;
    pipeline_.dispatch(cmd, set, &push, push.carriedCount);
}

}  // namespace dao

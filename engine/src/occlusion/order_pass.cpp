// Receiver order pass: shaders/order.comp.
#include "dao/passes.h"
#include "order_comp.h"

namespace dao {

OrderPass::OrderPass(gpu::Context& context, const gpu::Buffer& leaves, const gpu::Buffer& vertices,
                     const gpu::Buffer& evaluations, const gpu::Buffer& ordered, const gpu::Buffer& refineList,
                     const gpu::Buffer& refineKeys, uint32_t receiverCount, uint32_t refineCapacity)
    : pipeline_(context, order_comp_spv, sizeof(order_comp_spv), DAO_ORDER_BINDINGS, sizeof(shader::OrderPush)),
      set_(pipeline_.makeSet({{DAO_ORDER_LEAVES, &leaves},
                              {DAO_ORDER_VERTICES, &vertices},
                              {DAO_ORDER_EVALUATIONS, &evaluations},
                              {DAO_ORDER_ORDERED, &ordered},
                              {DAO_ORDER_REFINE_LIST, &refineList},
                              {DAO_ORDER_REFINE_KEYS, &refineKeys}})),
      receiverCount_(receiverCount),
      refineCapacity_(refineCapacity) {}

void OrderPass::record(VkCommandBuffer cmd, bool sort) {
    if (receiverCount_ == 0) return;
    const shader::OrderPush push{receiverCount_, sort ? 1u : 0u, 0u};
    pipeline_.dispatch(cmd, set_, &push, receiverCount_);
}

void OrderPass::recordRefineList(VkCommandBuffer cmd) {
    if (refineCapacity_ == 0) return;
    const shader::OrderPush push{refineCapacity_, 1u, 1u};
    pipeline_.dispatch(cmd, set_, &push, refineCapacity_);
}

}  // namespace dao

// Receiver order pass: shaders/order.comp.
#include "dao/passes.h"
#include "order_comp.h"

namespace dao {

OrderPass::OrderPass(gpu::Context& context, const gpu::Buffer& leaves, const gpu::Buffer& vertices,
                     const gpu::Buffer& evaluations, const gpu::Buffer& ordered, uint32_t receiverCount)
    : pipeline_(context, order_comp_spv, sizeof(order_comp_spv), DAO_ORDER_BINDINGS, sizeof(shader::OrderPush)),
      set_(pipeline_.makeSet({{DAO_ORDER_LEAVES, &leaves},
                              {DAO_ORDER_VERTICES, &vertices},
                              {DAO_ORDER_EVALUATIONS, &evaluations},
                              {DAO_ORDER_ORDERED, &ordered}})),
      receiverCount_(receiverCount) {}

void OrderPass::record(VkCommandBuffer cmd, bool sort) {
    if (receiverCount_ == 0) return;
    const shader::OrderPush push{receiverCount_, sort ? 1u : 0u};
    pipeline_.dispatch(cmd, set_, &push, receiverCount_);
}

}  // namespace dao

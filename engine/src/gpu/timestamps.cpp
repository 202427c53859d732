// GPU timestamp scopes: two queries per scope, read back after the submission completed.
#include "dao/gpu.h"

namespace dao::gpu {

bool Timestamps::available(const Context& context) {
    uint32_t count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(context.physicalDevice, &count, nullptr);
    std::vector<VkQueueFamilyProperties> families(count);
    vkGetPhysicalDeviceQueueFamilyProperties(context.physicalDevice, &count, families.data());
    return context.properties.limits.timestampComputeAndGraphics && context.queueFamily < count &&
           families[context.queueFamily].timestampValidBits > 0;
}

Timestamps::Timestamps(Context& context, uint32_t maxScopes) : context_(context), maxScopes_(maxScopes) {
    supported_ = available(context);
    periodNs_ = context.properties.limits.timestampPeriod;
    if (!supported_) return;
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = 2 * maxScopes;
    checkCreate(vkCreateQueryPool(context.device, &info, nullptr, &pool_), pool_, "vkCreateQueryPool");
}

Timestamps::~Timestamps() {
    if (pool_) vkDestroyQueryPool(context_.device, pool_, nullptr);
}

void Timestamps::reset(VkCommandBuffer cmd) {
    names_.clear();
    if (supported_) vkCmdResetQueryPool(cmd, pool_, 0, 2 * maxScopes_);
}

void Timestamps::begin(VkCommandBuffer cmd, const char* name) {
    open_ = names_.size() < maxScopes_;  // a scope past the last is not timed (nor is its end)
    if (!open_) return;
    names_.emplace_back(name);
    if (supported_)
        vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, pool_,
                             2 * static_cast<uint32_t>(names_.size() - 1));
}

void Timestamps::end(VkCommandBuffer cmd) {
    if (!open_) return;
    open_ = false;
    if (supported_)
        vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, pool_,
                             2 * static_cast<uint32_t>(names_.size() - 1) + 1);
}

std::vector<Timestamps::Scope> Timestamps::read() {
    std::vector<Scope> scopes;
    if (names_.empty()) return scopes;
    std::vector<uint64_t> ticks(2 * names_.size(), 0);
    if (supported_) {
        check(vkGetQueryPoolResults(context_.device, pool_, 0, static_cast<uint32_t>(ticks.size()),
                                    ticks.size() * sizeof(uint64_t), ticks.data(), sizeof(uint64_t),
                                    VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
              "vkGetQueryPoolResults");
    }
    for (size_t i = 0; i < names_.size(); ++i) {
        double ms = supported_ ? double(ticks[2 * i + 1] - ticks[2 * i]) * periodNs_ * 1e-6 : 0.0;
        scopes.push_back({names_[i], ms});
    }
    return scopes;
}

}  // namespace dao::gpu

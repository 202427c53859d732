// Refit pass: shaders/refit.comp, one dispatch per level.
#include "dao/passes.h"
#include "refit_comp.h"

namespace dao {

RefitPass::RefitPass(gpu::Context& context, const gpu::Buffer& disks, const gpu::Buffer& pass1, const gpu::Buffer& nodes,
                     const gpu::Buffer& albedo, const gpu::Buffer& final, const gpu::Buffer& indirect,
                     const gpu::Buffer& radiance, const std::vector<Hierarchy::Level>& levels)
    : pipeline_(context, refit_comp_spv, sizeof(refit_comp_spv), DAO_REFIT_BINDINGS, sizeof(shader::RefitPush)),
      set_(pipeline_.makeSet({{DAO_REFIT_DISKS, &disks}, {DAO_REFIT_PASS1, &pass1}, {DAO_REFIT_NODES, &nodes},
                              {DAO_REFIT_ALBEDO, &albedo}, {DAO_REFIT_FINAL, &final}, {DAO_REFIT_INDIRECT, &indirect},
                              {DAO_REFIT_RADIANCE, &radiance}})),
      levels_(levels) {}

void RefitPass::record(VkCommandBuffer cmd, uint32_t mode, uint32_t bounce) {
    for (size_t l = 0; l < levels_.size(); ++l) {
        // Level l reads what level l - 1 wrote (and level 0 what the disks or pass 1 wrote).
        if (l > 0)
            gpu::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                               VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                               VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
        const shader::RefitPush push{levels_[l].first, levels_[l].count, static_cast<uint32_t>(l), mode, bounce};
        pipeline_.dispatch(cmd, set_, &push, levels_[l].count);
    }
}

}  // namespace dao

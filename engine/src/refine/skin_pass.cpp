// Skin pass: shaders/skin.comp.
#include "dao/passes.h"
#include "skin_comp.h"

namespace dao {

SkinPass::SkinPass(gpu::Context& context, const gpu::Buffer& cage, const gpu::Buffer& palette,
                   const gpu::Buffer& skinned, const gpu::Buffer& morphRanges, const gpu::Buffer& morphDeltas,
                   const gpu::Buffer& morphWeights, const gpu::Buffer& influenceRanges,
                   const gpu::Buffer& influences, uint32_t vertexCount)
    : pipeline_(context, skin_comp_spv, sizeof(skin_comp_spv), DAO_SKIN_BINDINGS, sizeof(shader::SkinPush)),
      set_(pipeline_.makeSet({{DAO_SKIN_CAGE, &cage}, {DAO_SKIN_PALETTE, &palette}, {DAO_SKIN_SKINNED, &skinned},
                              {DAO_SKIN_MORPH_RANGES, &morphRanges}, {DAO_SKIN_MORPH_DELTAS, &morphDeltas},
                              {DAO_SKIN_MORPH_WEIGHTS, &morphWeights}, {DAO_SKIN_INFLUENCE_RANGES, &influenceRanges},
                              {DAO_SKIN_INFLUENCES, &influences}})) {
    push_.vertexCount = vertexCount;
}

void SkinPass::record(VkCommandBuffer cmd) { pipeline_.dispatch(cmd, set_, &push_, push_.vertexCount); }

}  // namespace dao

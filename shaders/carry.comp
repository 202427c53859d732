#version 450
// Carry pass (coarse receivers): every refined vertex that did not receive takes the weighted sum
// of its parents' results (ReceiverCarry in engine/include/dao/geometry.h): accessibility summed,
// bent normal summed and normalised. Reads only receivers and writes only carried vertices, so it
// works in place. After pass 1 it also lists the carried vertices where the carry is unreliable.
// For the indirect light (push.plain) the weighted sum of the parents' vectors, as it is.
// Every per-lane read goes through a texel view (on llvmpipe a storage-buffer load at per-lane
// indices is a loop over the lanes; a texel fetch is one gather): the receivers' results as
// RGBA32F, the carried vertices, sources and weights (their float bits) as R32UI, the ranges as
// RG32UI. Only the carried vertices' results are written, through the storage buffer.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = DAO_CARRY_RESULTS) writeonly buffer Results { Occlusion results[]; };
layout(binding = DAO_CARRY_RESULT_TEXELS) uniform samplerBuffer resultTexels;  // Occlusion
layout(binding = DAO_CARRY_CARRIED) uniform usamplerBuffer carriedTexels;
layout(binding = DAO_CARRY_RANGES) uniform usamplerBuffer ranges;    // StencilRange
layout(binding = DAO_CARRY_SOURCES) uniform usamplerBuffer sources;
layout(binding = DAO_CARRY_WEIGHTS) uniform usamplerBuffer weights;  // float bits
// Carried vertices whose parents' accessibility changes or bends by about push.tolerance or more
// (carrySpread), with their refineWeight: the occlusion pass then computes them directly and mixes (DAO_RECEIVERS_REFINED).
// The host zeroes refineCount each frame.
layout(std430, binding = DAO_CARRY_REFINE_LIST) buffer RefineList { uint refineCount; uint refineWords[]; };
// Each listed vertex's key for the receiver order (OrderPass): the evaluations its parents' walks
// made in this pass, summed (a walk's length is about its neighbours').
layout(binding = DAO_CARRY_EVALUATIONS) uniform usamplerBuffer evaluationTexels;
layout(std430, binding = DAO_CARRY_REFINE_KEYS) writeonly buffer RefineKeys { uint refineKeys[]; };

layout(push_constant) uniform Push { CarryPush push; };

void main() {
    uint i = DAO_INVOCATION_INDEX;
    if (i >= push.carriedCount) return;
    uvec2 r = texelFetch(ranges, int(i)).xy;  // (begin, count)
    uint carried = texelFetch(carriedTexels, int(i)).x;
    vec4 sum = vec4(0.0);
    vec4 range = vec4(2.0, -1.0, 2.0, -1.0);  // (carrySpread)
    uint key = 0u;
    for (uint k = r.x; k < r.x + r.y; ++k) {
        int parent = int(texelFetch(sources, int(k)).x);
        vec4 source = texelFetch(resultTexels, parent);
        if (push.collect != 0u) key += texelFetch(evaluationTexels, parent).x & ~DAO_WALK_CUT_SHORT;
        float w = uintBitsToFloat(texelFetch(weights, int(k)).x);
        sum += w * source;
        range = carryRange(range, source.w, w);
    }
    // One atomic per subgroup, lanes in order: the list keeps the order of `carried` (leaf order,
    // so neighbouring receivers walk together in the occlusion pass) within each subgroup's run;
    // with the receiver walk OrderPass then sorts each block of the list by the keys.
    float weight = refineWeight(carrySpread(range, sum.w), push.tolerance);
    bool refine = push.collect != 0u && weight > 0.0;
    uvec4 ballot = subgroupBallot(refine);
    uint total = subgroupBallotBitCount(ballot);
    uint base = 0u;
    if (subgroupElect() && total > 0u) base = atomicAdd(refineCount, total);
    base = subgroupBroadcastFirst(base);
    if (refine) {
        uint slot = base + subgroupBallotExclusiveBitCount(ballot);
        refineWords[2u * slot] = carried;
        refineWords[2u * slot + 1u] = floatBitsToUint(weight);
        refineKeys[slot] = key;
    }
    if (push.plain != 0u) {  // the indirect light: the weighted sum itself
        results[carried].bentAccessibility = sum;
        return;
    }
    float len = length(sum.xyz);
    vec3 bent = len > 0.0 ? sum.xyz / len : texelFetch(resultTexels, int(texelFetch(sources, int(r.x)).x)).xyz;
    results[carried].bentAccessibility = vec4(bent, sum.w);
}

#version 450
// Receiver order pass (coarse receivers, the receiver walk): within each block of DAO_GROUP_SIZE
// coarse receivers, the receivers sorted by the emitters their walks evaluated in the last frame
// (ties keep their order). On llvmpipe a subgroup runs until its longest walk ends, so lanes with
// walks of about the same length waste less: a block of neighbouring receivers keeps its place,
// only the lanes within it change (docs/PERFORMANCE.md, session 22). A receiver's result does not
// depend on its lane, so the results are the same in any order. The blocks are the occlusion
// pass's workgroups (its invocation i takes listed receiver i).
// The refine list (push.refine 1) is sorted in place the same way, after the carry wrote it, by
// the keys the carry gave its entries: their parents' evaluations in this pass, summed (the list
// changes from frame to frame, so its vertices' own last counts are mostly stale). Each group
// reads its block before the barrier and writes it back after; the blocks are the refine
// dispatch's (spreadBlock in shared.h).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = DAO_ORDER_LEAVES) readonly buffer Leaves { uint leaves[]; };
layout(std430, binding = DAO_ORDER_VERTICES) readonly buffer Vertices { uint vertices[]; };
layout(std430, binding = DAO_ORDER_EVALUATIONS) readonly buffer Evaluations { uint evaluations[]; };
layout(std430, binding = DAO_ORDER_ORDERED) writeonly buffer Ordered { uint ordered[]; };
layout(std430, binding = DAO_ORDER_REFINE_LIST) buffer RefineList { uint refineCount; uint refineWords[]; };
layout(std430, binding = DAO_ORDER_REFINE_KEYS) readonly buffer RefineKeys { uint refineKeys[]; };

layout(push_constant) uniform Push { OrderPush push; };

// The block's keys, four to a vector: llvmpipe loads shared memory lane by lane, so the rank's
// loop reads a quarter as many times.
shared uvec4 keys[DAO_GROUP_SIZE / 4u];

void main() {
    uint i = DAO_INVOCATION_INDEX;
    uint local = gl_LocalInvocationID.x;
    bool refine = push.refine != 0u;
    uint count = refine ? min(refineCount, push.count) : push.count;
    if (i - local >= count) return;  // (the whole group: the refine list is dispatched at its largest size)
    bool listed = i < count;
    uint word = listed ? (refine ? refineWords[2u * i] : leaves[i]) : 0u;
    uint weight = listed && refine ? refineWords[2u * i + 1u] : 0u;
    // Past the list: last. The count without the cut-short flag; with sort 0 every key ties.
    uint key = !listed ? 0xFFFFFFFFu
             : push.sort == 0u ? 0u
             : refine ? refineKeys[i] : evaluations[vertices[i]] & ~DAO_WALK_CUT_SHORT;
    keys[local / 4u][local % 4u] = key;
    memoryBarrierBuffer();  // (the refine list is rewritten in place below: every read first)
    barrier();
    uint rank = 0u;
    for (uint j = 0u; j < DAO_GROUP_SIZE / 4u; ++j) {
        uvec4 k = keys[j];
        uvec4 index = uvec4(4u * j) + uvec4(0u, 1u, 2u, 3u);
        bvec4 before = bvec4(uvec4(lessThan(k, uvec4(key))) | (uvec4(equal(k, uvec4(key))) & uvec4(lessThan(index, uvec4(local)))));
        rank += uint(before.x) + uint(before.y) + uint(before.z) + uint(before.w);
    }
    if (!listed) return;
    uint slot = i - local + rank;
    if (refine) {
        refineWords[2u * slot] = word;
        refineWords[2u * slot + 1u] = weight;
    } else {
        ordered[slot] = word;
    }
}

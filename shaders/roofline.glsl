// Roofline kernels for dao-bench --roofline: the plainest disk sum (emitterShadow, formfactor
// kernel, back faces, no bins, no hierarchy) of every receiver over the emitters
// [0, emitterCount), written as sums[receiver]. Two ways to read the emitters:
// roofline_direct.comp reads each emitter from the storage buffer inside the loop (every lane the
// same address); roofline_shared.comp loads one emitter per lane and passes them around the
// subgroup with subgroupShuffle, as the occlusion walk does. Two shaders rather than one with a
// mode: on llvmpipe every branch of a shader runs.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = DAO_ROOFLINE_DISKS) readonly buffer Disks { Disk disks[]; };
layout(std430, binding = DAO_ROOFLINE_SUMS) writeonly buffer Sums { float sums[]; };

layout(push_constant) uniform Push { RooflinePush push; };

void main() {
    uint i = DAO_INVOCATION_INDEX;
    bool hasReceiver = i < push.receiverCount;
    Disk r = disks[min(i, push.receiverCount - 1u)];
    vec3 p = r.positionArea.xyz, n = r.normal.xyz;
    float sum = 0.0;
#ifdef DAO_ROOFLINE_SHARED
    uint lane = gl_SubgroupInvocationID;
    for (uint base = 0u; base < push.emitterCount; base += gl_SubgroupSize) {
        uint j = min(base + lane, push.emitterCount - 1u);
        vec4 positionArea = disks[j].positionArea;
        vec4 normal = disks[j].normal;
        uint run = min(gl_SubgroupSize, push.emitterCount - base);
        for (uint c = 0u; c < run; ++c) {
            vec4 e = subgroupShuffle(positionArea, c);
            vec4 en = subgroupShuffle(normal, c);
            sum += emitterShadow(p, n, e.xyz, en.xyz, e.w, DAO_KERNEL_FORMFACTOR, DAO_FACING_BACK).w;
        }
    }
#else
    for (uint j = 0u; j < push.emitterCount; ++j) {
        Disk e = disks[j];
        sum += emitterShadow(p, n, e.positionArea.xyz, e.normal.xyz, e.positionArea.w, DAO_KERNEL_FORMFACTOR,
                             DAO_FACING_BACK).w;
    }
#endif
    if (hasReceiver) sums[i] = sum;
}

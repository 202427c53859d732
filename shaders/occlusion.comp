#version 450
// Occlusion pass (1 or 2): for every receiver, a stackless walk of the disk hierarchy sums the
// shadow of the emitters (emitterShadow in shared.h). A cluster with d^2 > tau * area stands in
// for its subtree; leaves always count. Pass 2 scales each emitter's shadow by that emitter's own
// pass-1 accessibility (normalAccessibility.w, refitted) and blends with the receiver's pass 1.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = 0) readonly buffer Disks { Disk disks[]; };
layout(std430, binding = 1) readonly buffer Nodes { DiskNode nodes[]; };
layout(std430, binding = 2) buffer Pass1 { Occlusion pass1[]; };
layout(std430, binding = 3) writeonly buffer Final { Occlusion final[]; };
layout(std430, binding = 4) writeonly buffer Evaluations { uint evaluations[]; };

layout(push_constant) uniform Push { OcclusionPush push; };

float shadow = 0.0;
vec3 bent;
uint count = 0u;

void accumulate(vec3 p, vec3 n, DiskNode e) {
    vec4 s = emitterShadow(p, n, e.positionArea.xyz, e.normalAccessibility.xyz, e.positionArea.w, push.kernel,
                           emitterFacing(push.facing, e.links.w));
    float weight = push.pass == 2u ? e.normalAccessibility.w : 1.0;
    shadow += weight * s.w;
    bent -= (weight * s.w) * s.xyz;
    count++;
}

void main() {
    uint v = gl_GlobalInvocationID.x;
    if (v >= push.receiverCount) return;
    vec3 p = disks[v].positionArea.xyz;
    vec3 n = disks[v].normal.xyz;
    bent = n;
    if (push.brute != 0u) {
        for (uint i = 0u; i < push.leafCount; ++i) accumulate(p, n, nodes[i]);
    } else {
        uint node = push.root;
        while (node != DAO_NO_VERTEX) {
            DiskNode e = nodes[node];
            vec3 d = e.positionArea.xyz - p;
            if (e.links.x == DAO_NO_VERTEX || dot(d, d) > push.threshold * e.positionArea.w) {
                accumulate(p, n, e);
                node = e.links.y;
            } else {
                node = e.links.x;
            }
        }
    }
    float len = length(bent);
    Occlusion o;
    o.bentAccessibility = vec4(len > 0.0 ? bent / len : n, 1.0 - clamp(shadow, 0.0, 1.0));
    if (push.pass == 1u) {
        pass1[v] = o;
        if (push.passes == 1u) final[v] = o;
    } else {
        o.bentAccessibility.w = push.blend * o.bentAccessibility.w + (1.0 - push.blend) * pass1[v].bentAccessibility.w;
        final[v] = o;
    }
    evaluations[v] = count;
}

#version 450
// Refine pass: applies OpenSubdiv's stencil table to the skinned cage.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = DAO_STENCIL_SKINNED) readonly buffer SkinnedCage { vec4 cage[]; };
layout(std430, binding = DAO_STENCIL_RANGES) readonly buffer Ranges { StencilRange ranges[]; };
layout(std430, binding = DAO_STENCIL_SOURCES) readonly buffer Sources { uint sources[]; };
layout(std430, binding = DAO_STENCIL_WEIGHTS) readonly buffer Weights { float weights[]; };
layout(std430, binding = DAO_STENCIL_REFINED) writeonly buffer Refined { vec4 refined[]; };

layout(push_constant) uniform Push { StencilPush push; };

void main() {
    uint i = DAO_INVOCATION_INDEX;
    if (i >= push.refinedCount) return;
    StencilRange r = ranges[i];
    vec3 p = vec3(0.0);
    for (uint k = r.begin; k < r.begin + r.count; ++k) {
        p += weights[k] * cage[sources[k]].xyz;
    }
    refined[i] = vec4(p, 1.0);
}

#version 450
// Carry pass (coarse receivers): every refined vertex that did not receive takes the weighted sum
// of its parents' results (ReceiverCarry in engine/include/dao/geometry.h): accessibility summed,
// bent normal summed and normalised. Reads only receivers and writes only carried vertices, so it
// works in place.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = 0) buffer Results { Occlusion results[]; };
layout(std430, binding = 1) readonly buffer Carried { uint carried[]; };
layout(std430, binding = 2) readonly buffer Ranges { StencilRange ranges[]; };
layout(std430, binding = 3) readonly buffer Sources { uint sources[]; };
layout(std430, binding = 4) readonly buffer Weights { float weights[]; };

layout(push_constant) uniform Push { CarryPush push; };

void main() {
    uint i = DAO_INVOCATION_INDEX;
    if (i >= push.carriedCount) return;
    StencilRange r = ranges[i];
    vec4 sum = vec4(0.0);
    for (uint k = r.begin; k < r.begin + r.count; ++k) sum += weights[k] * results[sources[k]].bentAccessibility;
    float len = length(sum.xyz);
    vec3 bent = len > 0.0 ? sum.xyz / len : results[sources[r.begin]].bentAccessibility.xyz;
    results[carried[i]].bentAccessibility = vec4(bent, sum.w);
}

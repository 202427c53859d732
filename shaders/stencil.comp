#version 450
// Refine pass: applies OpenSubdiv's stencil table to the skinned cage. Every input is read through
// a texel view (on llvmpipe a storage-buffer load at per-lane indices is a loop over the lanes; a
// texel fetch is one gather): the cage as RGBA32F, the ranges as RG32UI, sources and weights (their
// float bits) as R32UI.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(binding = DAO_STENCIL_SKINNED) uniform samplerBuffer cage;
layout(binding = DAO_STENCIL_RANGES) uniform usamplerBuffer ranges;    // StencilRange
layout(binding = DAO_STENCIL_SOURCES) uniform usamplerBuffer sources;
layout(binding = DAO_STENCIL_WEIGHTS) uniform usamplerBuffer weights;  // float bits
layout(std430, binding = DAO_STENCIL_REFINED) writeonly buffer Refined { vec4 refined[]; };

layout(push_constant) uniform Push { StencilPush push; };

void main() {
    uint i = DAO_INVOCATION_INDEX;
    if (i >= push.refinedCount) return;
    uvec2 r = texelFetch(ranges, int(i)).xy;  // (begin, count)
    vec3 p = vec3(0.0);
    for (uint k = r.x; k < r.x + r.y; ++k) {
        p += uintBitsToFloat(texelFetch(weights, int(k)).x) * texelFetch(cage, int(texelFetch(sources, int(k)).x)).xyz;
    }
    refined[i] = vec4(p, 1.0);
}

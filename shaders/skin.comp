#version 450
// Skin pass: linear blend skinning of the control cage with the scene-wide joint palette.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = DAO_SKIN_CAGE) readonly buffer CageVertices { CageVertex cage[]; };
layout(std430, binding = DAO_SKIN_PALETTE) readonly buffer Palette { mat4 palette[]; };
layout(std430, binding = DAO_SKIN_SKINNED) writeonly buffer SkinnedCage { vec4 skinned[]; };

layout(push_constant) uniform Push { SkinPush push; };

void main() {
    uint i = DAO_INVOCATION_INDEX;
    if (i >= push.vertexCount) return;
    CageVertex v = cage[i];
    vec4 p = vec4(0.0);
    // Same order of operations as dao::skinPoint on the CPU.
    for (int j = 0; j < 4; ++j) {
        p += v.weights[j] * (palette[v.joints[j]] * v.restPosition);
    }
    skinned[i] = vec4(p.xyz, 1.0);
}

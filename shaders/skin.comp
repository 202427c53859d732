#version 450
// Skin pass: morph targets, then linear blend skinning of the control cage with the scene-wide
// joint palette (glTF's order). Same order of operations as dao::skinCage on the CPU.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = DAO_SKIN_CAGE) readonly buffer CageVertices { CageVertex cage[]; };
layout(std430, binding = DAO_SKIN_PALETTE) readonly buffer Palette { mat4 palette[]; };
layout(std430, binding = DAO_SKIN_SKINNED) writeonly buffer SkinnedCage { vec4 skinned[]; };
layout(std430, binding = DAO_SKIN_MORPH_RANGES) readonly buffer MorphRanges { MorphRange morphRanges[]; };
layout(std430, binding = DAO_SKIN_MORPH_DELTAS) readonly buffer MorphDeltas { MorphDelta morphDeltas[]; };
layout(std430, binding = DAO_SKIN_MORPH_WEIGHTS) readonly buffer MorphWeights { float morphWeights[]; };
layout(std430, binding = DAO_SKIN_INFLUENCE_RANGES) readonly buffer InfluenceRanges { InfluenceRange influenceRanges[]; };
layout(std430, binding = DAO_SKIN_INFLUENCES) readonly buffer Influences { Influence influences[]; };

layout(push_constant) uniform Push { SkinPush push; };

void main() {
    uint i = DAO_INVOCATION_INDEX;
    if (i >= push.vertexCount) return;
    CageVertex v = cage[i];
    vec3 rest = v.restPosition.xyz;
    MorphRange r = morphRanges[i];
    for (uint k = r.begin; k < r.begin + r.count; ++k) rest += morphWeights[morphDeltas[k].target] * morphDeltas[k].delta;
    vec4 p = vec4(0.0);
    for (int j = 0; j < 4; ++j) {
        if (v.weights[j] != 0.0) p += v.weights[j] * (palette[v.joints[j]] * vec4(rest, 1.0));
    }
    // Influences beyond four (JOINTS_1/WEIGHTS_1, ...): the CPU adds them in xyz after the first four.
    vec3 q = p.xyz;
    InfluenceRange more = influenceRanges[i];
    for (uint k = more.begin; k < more.begin + more.count; ++k)
        q += (influences[k].weight * (palette[influences[k].joint] * vec4(rest, 1.0))).xyz;
    skinned[i] = vec4(q, 1.0);
}

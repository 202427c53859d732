#version 450
// Shade pass, vertex stage: pulls the refined position, disk normal, base colour, accessibility,
// bent normal and cluster id of each vertex from the storage buffers the compute passes wrote, and
// hands the fragment stage only what the display mode needs. On llvmpipe every interpolated
// varying costs triangle setup (five of them took 60 % of the pass at 75k triangles; one vec4 and
// one flat uint take 30 %), so the shaded mode sends accessibility and the two dot products the
// lighting uses: the environment is linear in the bent normal's y, the key light in
// dot(normal, light). The base colour goes flat, packed in a uint.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(std430, binding = 0) readonly buffer Refined { vec4 positions[]; };
layout(std430, binding = 1) readonly buffer Disks { Disk disks[]; };
layout(std430, binding = 2) readonly buffer Colors { vec4 colors[]; };
layout(std430, binding = 3) readonly buffer Final { Occlusion occlusion[]; };
layout(std430, binding = 4) readonly buffer Clusters { uint clusters[]; };

layout(push_constant) uniform Push { ShadePush push; };

// shaded: (accessibility, the bent normal's y, dot(normal, light), 0), seen from the front face;
// ao, bent, normals: the value to show in rgb.
layout(location = 0) out vec4 outSurface;
// shaded: the base colour (packUnorm4x8); clusters: the cluster id.
layout(location = 1) flat out uint outFlat;

void main() {
    uint i = uint(gl_VertexIndex);
    vec3 p = positions[i].xyz;
    vec3 n = disks[i].normal.xyz;
    vec4 bentAccessibility = occlusion[i].bentAccessibility;
    float accessibility = clamp(bentAccessibility.w, 0.0, 1.0);
    vec3 bent = length(bentAccessibility.xyz) > 0.0 ? normalize(bentAccessibility.xyz) : n;
    outFlat = 0u;
    if (push.mode == DAO_MODE_AO) {
        outSurface = vec4(vec3(accessibility), 1.0);
    } else if (push.mode == DAO_MODE_BENT) {
        outSurface = vec4(0.5 * bent + 0.5, 1.0);
    } else if (push.mode == DAO_MODE_NORMALS) {
        outSurface = vec4(0.5 * n + 0.5, 1.0);
    } else if (push.mode == DAO_MODE_CLUSTERS) {
        outSurface = vec4(0.0);
        outFlat = clusters[push.clusterLevel * push.vertexCount + i];
    } else {
        outSurface = vec4(accessibility, bent.y, dot(n, push.lightDirection.xyz), 0.0);
        outFlat = packUnorm4x8(clamp(colors[i], 0.0, 1.0));
    }
    gl_Position = push.viewProjection * vec4(p, 1.0);
}

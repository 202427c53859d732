#version 450
// Shade pass, vertex stage: pulls the surface point (a refined vertex with its texture coordinates
// and base colour), then the refined position, disk normal, accessibility, bent normal and cluster
// of its vertex from the storage buffers the compute passes wrote, and hands the fragment stage
// only what the display mode needs. On llvmpipe every interpolated varying costs triangle setup
// (five of them took 60 % of the pass at 75k triangles; two vec4 take 30 %), so the shaded mode
// sends accessibility and the two dot products the lighting uses (the environment is linear in the
// bent normal's y, the key light in dot(normal, light)), the base colour, and the texture
// coordinates in the two spare components.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(std430, binding = DAO_SHADE_SURFACE) readonly buffer Surface { SurfacePoint points[]; };
layout(std430, binding = DAO_SHADE_POSITIONS) readonly buffer Refined { vec4 positions[]; };
layout(std430, binding = DAO_SHADE_DISKS) readonly buffer Disks { Disk disks[]; };
layout(std430, binding = DAO_SHADE_OCCLUSION) readonly buffer Final { Occlusion occlusion[]; };
layout(std430, binding = DAO_SHADE_CLUSTERS) readonly buffer Clusters { uint clusters[]; };
layout(std430, binding = DAO_SHADE_INDIRECT) readonly buffer Indirect { vec4 indirect[]; };

layout(push_constant) uniform Push { ShadePush push; };

// shaded: (accessibility, the bent normal's y, dot(normal, light)), seen from the front face;
// ao, bent, normals, clusters: the colour to show. w: the texture's u.
layout(location = 0) out vec4 outSurface;
// shaded, albedo: the base colour (factor x COLOR_0) in rgb; w: the texture's v.
layout(location = 1) out vec4 outColor;
#ifdef DAO_SHADE_WITH_INDIRECT
// shaded: the indirect irradiance. Only the variant for frames with indirect light
// (ShadePush.indirect, shade_vert_indirect_spv) has it: on llvmpipe this third varying cost as
// much as the rest of the raster pass (CesiumMan subdiv 2: 32-34 ms with it, 8.5-9 without), even
// unread (a specialization constant that folds the fragment stage's use away keeps the cost).
layout(location = 2) out vec3 outIndirect;
#endif

// A colour per cluster id (the clusters view).
vec3 clusterColor(uint id) {
    uint h = id * 2654435761u;
    h ^= h >> 15;
    h *= 2246822519u;
    h ^= h >> 13;
    return vec3(float(h & 255u), float((h >> 8) & 255u), float((h >> 16) & 255u)) / 255.0 * 0.8 + 0.2;
}

void main() {
    SurfacePoint point = points[gl_VertexIndex];
    uint i = point.vertex;
    vec3 p = positions[i].xyz;
    vec3 n = disks[i].normal.xyz;
    vec4 bentAccessibility = occlusion[i].bentAccessibility;
    float accessibility = clamp(bentAccessibility.w, 0.0, 1.0);
    vec3 bent = length(bentAccessibility.xyz) > 0.0 ? normalize(bentAccessibility.xyz) : n;
    outColor = vec4(clamp(point.color.rgb, 0.0, 1.0), point.uv.y);
    if (push.mode == DAO_MODE_AO) {
        outSurface = vec4(vec3(accessibility), 1.0);
    } else if (push.mode == DAO_MODE_BENT) {
        outSurface = vec4(0.5 * bent + 0.5, 1.0);
    } else if (push.mode == DAO_MODE_NORMALS) {
        outSurface = vec4(0.5 * n + 0.5, 1.0);
    } else if (push.mode == DAO_MODE_CLUSTERS) {
        outSurface = vec4(clusterColor(clusters[push.clusterLevel * push.vertexCount + i]), 1.0);
    } else {
        outSurface = vec4(accessibility, bent.y, dot(n, push.lightDirection.xyz), 0.0);
    }
    outSurface.w = point.uv.x;
#ifdef DAO_SHADE_WITH_INDIRECT
    outIndirect = push.mode == DAO_MODE_SHADED ? indirect[i].rgb : vec3(0.0);
#endif
    gl_Position = push.viewProjection * vec4(p, 1.0);
}

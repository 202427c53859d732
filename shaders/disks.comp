#version 450
// Disks pass: one disk per refined vertex from the deformed surface. Each vertex gathers its
// adjacent faces in a fixed order (no atomics), so the result is bitwise reproducible, and the
// reach of the near polygons it owns (the leaf's bounds for horizon culling).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

// Every input is read through a texel view (gpu::Binding: on llvmpipe a fetch at per-lane indices
// is one vector gather, a storage-buffer load a loop over the lanes).
layout(binding = DAO_DISKS_REFINED) uniform samplerBuffer positionTexels;            // vec4, RGBA32F
layout(binding = DAO_DISKS_FACES) uniform usamplerBuffer faces;                      // uvec4, RGBA32UI
layout(binding = DAO_DISKS_RANGES) uniform usamplerBuffer ranges;                    // AdjacencyRange, RG32UI
layout(binding = DAO_DISKS_ADJACENT_FACES) uniform usamplerBuffer adjacentFaces;     // uint, R32UI
layout(std430, binding = DAO_DISKS_DISKS) writeonly buffer Disks { Disk disks[]; };
layout(binding = DAO_DISKS_OWNED_RANGES) uniform usamplerBuffer ownedRanges;         // AdjacencyRange, RG32UI
layout(binding = DAO_DISKS_OWNED_POLYGONS) uniform usamplerBuffer ownedPolygons;     // uvec4, RGBA32UI

vec3 position(uint v) { return texelFetch(positionTexels, int(v)).xyz; }

layout(push_constant) uniform Push { DisksPush push; };

// Twice the vector area of a triangle or planar quad (cross product of the diagonals for quads).
vec3 doubleVectorArea(uvec4 f) {
    vec3 a = position(f.x), b = position(f.y), c = position(f.z);
    if (f.w == DAO_NO_VERTEX) return cross(b - a, c - a);
    vec3 d = position(f.w);
    return cross(c - a, d - b);
}

void main() {
    uint i = DAO_INVOCATION_INDEX;
    if (i >= push.vertexCount) return;
    uvec2 r = texelFetch(ranges, int(i)).xy;  // (begin, count)
    vec3 normalSum = vec3(0.0);
    float area = 0.0;
    vec3 p = position(i);
    float reach = 0.0;
    for (uint k = r.x; k < r.x + r.y; ++k) {
        uvec4 f = texelFetch(faces, int(texelFetch(adjacentFaces, int(k)).x));
        vec3 n2 = doubleVectorArea(f);
        float n = (f.w == DAO_NO_VERTEX) ? 3.0 : 4.0;
        normalSum += n2;
        area += 0.5 * length(n2) / n;
    }
    uvec2 owned = texelFetch(ownedRanges, int(i)).xy;  // (begin, count)
    for (uint k = owned.x; k < owned.x + owned.y; ++k) {
        uvec4 q = texelFetch(ownedPolygons, int(k));
        uint w = nearCorner(q, 3u);
        reach = polygonReach(reach, p, position(q.x), position(q.y), position(q.z), w == DAO_NO_VERTEX ? p : position(w));
    }
    float len = length(normalSum);
    vec3 normal = len > 0.0 ? normalSum / len : vec3(0.0, 0.0, 1.0);
    disks[i].positionArea = vec4(p, area);
    disks[i].normal = vec4(normal, reach);
}

#version 450
// Disks pass: one disk per refined vertex from the deformed surface. Each vertex gathers its
// adjacent faces in a fixed order (no atomics), so the result is bitwise reproducible, and the
// reach of the near polygons it owns (the leaf's bounds for horizon culling).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = DAO_DISKS_REFINED) readonly buffer Refined { vec4 positions[]; };
layout(std430, binding = DAO_DISKS_FACES) readonly buffer Faces { uvec4 faces[]; };
layout(std430, binding = DAO_DISKS_RANGES) readonly buffer Ranges { AdjacencyRange ranges[]; };
layout(std430, binding = DAO_DISKS_ADJACENT_FACES) readonly buffer AdjacentFaces { uint adjacentFaces[]; };
layout(std430, binding = DAO_DISKS_DISKS) writeonly buffer Disks { Disk disks[]; };
layout(std430, binding = DAO_DISKS_OWNED_RANGES) readonly buffer OwnedRanges { AdjacencyRange ownedRanges[]; };
layout(std430, binding = DAO_DISKS_OWNED_POLYGONS) readonly buffer OwnedPolygons { uvec4 ownedPolygons[]; };

layout(push_constant) uniform Push { DisksPush push; };

// Twice the vector area of a triangle or planar quad (cross product of the diagonals for quads).
vec3 doubleVectorArea(uvec4 f) {
    vec3 a = positions[f.x].xyz, b = positions[f.y].xyz, c = positions[f.z].xyz;
    if (f.w == DAO_NO_VERTEX) return cross(b - a, c - a);
    vec3 d = positions[f.w].xyz;
    return cross(c - a, d - b);
}

void main() {
    uint i = DAO_INVOCATION_INDEX;
    if (i >= push.vertexCount) return;
    AdjacencyRange r = ranges[i];
    vec3 normalSum = vec3(0.0);
    float area = 0.0;
    vec3 p = positions[i].xyz;
    float reach = 0.0;
    for (uint k = r.begin; k < r.begin + r.count; ++k) {
        uvec4 f = faces[adjacentFaces[k]];
        vec3 n2 = doubleVectorArea(f);
        float n = (f.w == DAO_NO_VERTEX) ? 3.0 : 4.0;
        normalSum += n2;
        area += 0.5 * length(n2) / n;
    }
    AdjacencyRange owned = ownedRanges[i];
    for (uint k = owned.begin; k < owned.begin + owned.count; ++k) {
        uvec4 q = ownedPolygons[k];
        uint w = nearCorner(q, 3u);
        reach = polygonReach(reach, p, positions[q.x].xyz, positions[q.y].xyz, positions[q.z].xyz,
                             w == DAO_NO_VERTEX ? p : positions[w].xyz);
    }
    float len = length(normalSum);
    vec3 normal = len > 0.0 ? normalSum / len : vec3(0.0, 0.0, 1.0);
    disks[i].positionArea = vec4(p, area);
    disks[i].normal = vec4(normal, reach);
}

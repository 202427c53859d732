#version 450
// Shade pass, vertex stage: pulls the refined position, disk normal, base colour, accessibility,
// bent normal and cluster id of each vertex from the storage buffers the compute passes wrote.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(std430, binding = 0) readonly buffer Refined { vec4 positions[]; };
layout(std430, binding = 1) readonly buffer Disks { Disk disks[]; };
layout(std430, binding = 2) readonly buffer Colors { vec4 colors[]; };
layout(std430, binding = 3) readonly buffer Final { Occlusion occlusion[]; };
layout(std430, binding = 4) readonly buffer Clusters { uint clusters[]; };

layout(push_constant) uniform Push { ShadePush push; };

layout(location = 0) out vec3 outWorldPosition;
layout(location = 1) out vec3 outNormal;
layout(location = 2) out vec4 outColor;
layout(location = 3) out vec4 outBentAccessibility;
layout(location = 4) flat out uint outCluster;

void main() {
    uint i = uint(gl_VertexIndex);
    vec3 p = positions[i].xyz;
    outWorldPosition = p;
    outNormal = disks[i].normal.xyz;
    outColor = colors[i];
    outBentAccessibility = occlusion[i].bentAccessibility;
    outCluster = clusters[push.clusterLevel * push.vertexCount + i];
    gl_Position = push.viewProjection * vec4(p, 1.0);
}

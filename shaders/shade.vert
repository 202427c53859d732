#version 450
// Shade pass, vertex stage: pulls the refined position, the disk normal and the base colour of
// each vertex from the storage buffers the compute passes wrote (no vertex input bindings).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(std430, binding = 0) readonly buffer Refined { vec4 positions[]; };
layout(std430, binding = 1) readonly buffer Disks { Disk disks[]; };
layout(std430, binding = 2) readonly buffer Colors { vec4 colors[]; };

layout(push_constant) uniform Push { ShadePush push; };

layout(location = 0) out vec3 outWorldPosition;
layout(location = 1) out vec3 outNormal;
layout(location = 2) out vec4 outColor;

void main() {
    uint i = uint(gl_VertexIndex);
    vec3 p = positions[i].xyz;
    outWorldPosition = p;
    outNormal = disks[i].normal.xyz;
    outColor = colors[i];
    gl_Position = push.viewProjection * vec4(p, 1.0);
}

#version 450
// Depth-map baseline, raster stage: the refined surface seen from one direction (an orthographic
// view of the scene's bounding sphere), depth only. Vertex pulling from the refined positions.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(std430, binding = DAO_DEPTH_MAP_POSITIONS) readonly buffer Refined { vec4 positions[]; };
layout(std430, binding = DAO_DEPTH_MAP_VIEWS) readonly buffer Views { DepthMapView views[]; };

layout(push_constant) uniform Push { DepthMapPush push; };

void main() {
    gl_Position = views[push.view].viewProjection * vec4(positions[gl_VertexIndex].xyz, 1.0);
}

#version 450
// Depth-map baseline, lookup stage: every vertex, projected into each map of the batch, is visible
// along that map's direction d when it is no further from the viewer than the map's nearest
// surface plus a slope-scaled bias. It adds V max(0, n.d) (and V max(0, n.d) d for the bent normal)
// and max(0, n.d); the last batch writes accessibility = the first sum over the second, so a vertex
// in the open reads 1, and the bent normal = the direction of the visible sum.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = DAO_DEPTH_VISIBILITY_DISKS) readonly buffer Disks { Disk disks[]; };
layout(std430, binding = DAO_DEPTH_VISIBILITY_DEPTHS) readonly buffer Depths { float depths[]; };
layout(std430, binding = DAO_DEPTH_VISIBILITY_VIEWS) readonly buffer Views { DepthMapView views[]; };
layout(std430, binding = DAO_DEPTH_VISIBILITY_SUMS) buffer Sums { DepthSum sums[]; };
layout(std430, binding = DAO_DEPTH_VISIBILITY_FINAL) writeonly buffer Final { Occlusion final[]; };

layout(push_constant) uniform Push { DepthVisibilityPush push; };

void main() {
    uint i = DAO_INVOCATION_INDEX;
    if (i >= push.vertexCount) return;
    vec3 p = disks[i].positionArea.xyz;
    vec3 n = disks[i].normal.xyz;
    DepthSum sum;
    sum.visible = vec4(0.0);
    sum.total = vec4(0.0);
    if (push.first == 0u) sum = sums[i];
    float res = float(push.resolution);
    for (uint k = 0u; k < push.viewCount; ++k) {
        DepthMapView view = views[push.firstView + k];
        vec3 d = view.direction.xyz;
        float c = dot(n, d);
        if (c <= 0.0) continue;
        float texel = view.direction.w;
        vec4 q = view.viewProjection * vec4(p + push.normalOffset * texel * n, 1.0);
        vec2 uv = q.xy * 0.5 + 0.5;
        bool visible = true;  // outside the map nothing lies in front of it
        if (all(greaterThanEqual(uv, vec2(0.0))) && all(lessThan(uv, vec2(1.0)))) {
            uvec2 t = min(uvec2(uv * res), uvec2(push.resolution - 1u));
            float stored = depths[(k * push.resolution + t.y) * push.resolution + t.x];
            // Depth 0..1 spans the sphere's diameter, resolution texels: the bias is slopeBias texels.
            float tangent = sqrt(max(0.0, 1.0 - c * c)) / c;
            float bias = push.slopeBias * (1.0 + min(tangent, 8.0)) / res;
            visible = q.z <= stored + bias;
        }
        sum.total.x += c;
        if (visible) sum.visible += vec4(c * d, c);
    }
    if (push.last == 0u) {
        sums[i] = sum;
        return;
    }
    float len = length(sum.visible.xyz);
    Occlusion o;
    o.bentAccessibility = vec4(len > 0.0 ? sum.visible.xyz / len : n, sum.total.x > 0.0 ? sum.visible.w / sum.total.x : 1.0);
    final[i] = o;
}

#version 450
// Refit pass: one dispatch per level of the disk hierarchy, leaves upward. Mode 0 rebuilds the
// geometry (level 0 copies each leaf's disk, buried ones with no area, and its reach as the radius;
// clusters take the area sum and area-weighted means, and a sphere around their children's);
// mode 1 refits pass-1 accessibility (level 0 copies the receiver's value; clusters average);
// mode 2 the light each disk reflects, for the indirect light's gather (RefitPush in shared.h).
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = DAO_REFIT_DISKS) readonly buffer Disks { Disk disks[]; };
layout(std430, binding = DAO_REFIT_PASS1) readonly buffer Pass1 { Occlusion pass1[]; };
layout(std430, binding = DAO_REFIT_NODES) buffer Nodes { DiskNode nodes[]; };
// The same nodes as raw words, for the bits of the leaf normals' moments (accessibility.yzw,
// packNormalMoments): written and read as bits, never as floats.
layout(std430, binding = DAO_REFIT_NODES) buffer NodeWords { uvec4 nodeWords[]; };
layout(std430, binding = DAO_REFIT_ALBEDO) readonly buffer Albedo { vec4 albedo[]; };
layout(std430, binding = DAO_REFIT_FINAL) readonly buffer Final { Occlusion final[]; };
layout(std430, binding = DAO_REFIT_INDIRECT) readonly buffer Indirect { vec4 indirect[]; };
layout(std430, binding = DAO_REFIT_RADIANCE) buffer Radiance { vec4 radiance[]; };

layout(push_constant) uniform Push { RefitPush push; };

void main() {
    uint i = DAO_INVOCATION_INDEX;
    if (i >= push.count) return;
    uint index = push.first + i;
    uvec4 links = nodes[index].links;
    if (push.mode == DAO_REFIT_RADIANCE_MODE) {
        vec3 light = vec3(0.0);
        if (push.level == 0u) {
            uint v = nodeVertex(links);
            vec4 o = final[v].bentAccessibility;
            light = reflectedLight(albedo[v].rgb, o.w, o.y, dot(disks[v].normal.xyz, keyLightDirection()),
                                   push.bounce > 1u ? indirect[v].rgb : vec3(0.0));
        } else {
            float area = 0.0;
            for (uint c = nodeFirstChild(links); c < nodeFirstChild(links) + nodeChildCount(links); ++c) {
                area += nodes[c].positionArea.w;
                light += nodes[c].positionArea.w * radiance[c].rgb;
            }
            light = area > 0.0 ? light / area : radiance[nodeFirstChild(links)].rgb;
        }
        radiance[index] = vec4(light, 0.0);
        return;
    }
    if (push.level == 0u) {
        if (push.mode == 0u) {
            Disk d = disks[nodeVertex(links)];
            // A buried disk casts nothing (DAO_BURIED_BIT); its parents' means skip it too.
            nodes[index].positionArea = vec4(d.positionArea.xyz, nodeIsBuried(links) ? 0.0 : d.positionArea.w);
            nodes[index].normalRadius = d.normal;  // the disk's normal and reach
            nodeWords[4u * index + 3u].yzw = packNormalMoments(leafNormalMoments(d.normal.xyz)).yzw;
        } else {
            nodes[index].accessibility.x = pass1[nodeVertex(links)].bentAccessibility.w;
        }
        return;
    }
    float area = 0.0;
    if (push.mode == 0u) {
        vec3 p = vec3(0.0);
        NormalMoments sum = leafNormalMoments(vec3(0.0));
        for (uint c = nodeFirstChild(links); c < nodeFirstChild(links) + nodeChildCount(links); ++c) {
            float a = nodes[c].positionArea.w;
            area += a;
            p += a * nodes[c].positionArea.xyz;
            addNormalMoments(sum, unpackNormalMoments(nodeWords[4u * c + 3u], nodes[c].normalRadius.xyz), a);
        }
        uint first = nodeFirstChild(links);
        vec3 centre = area > 0.0 ? p / area : nodes[first].positionArea.xyz;
        nodes[index].positionArea = vec4(centre, area);
        float radius = 0.0;
        for (uint c = nodeFirstChild(links); c < nodeFirstChild(links) + nodeChildCount(links); ++c)
            radius = boundsRadius(radius, centre, nodes[c].positionArea.xyz, nodes[c].normalRadius.w);
        // No area (every leaf buried): the first child's normal and moments stand in.
        NormalMoments m = area > 0.0 ? finishNormalMoments(sum, area)
                                     : unpackNormalMoments(nodeWords[4u * first + 3u], nodes[first].normalRadius.xyz);
        float len = length(m.mean);
        nodes[index].normalRadius = vec4(len > 0.0 ? m.mean / len : nodes[first].normalRadius.xyz, radius);
        nodeWords[4u * index + 3u].yzw = packNormalMoments(m).yzw;
    } else {
        float weighted = 0.0;
        for (uint c = nodeFirstChild(links); c < nodeFirstChild(links) + nodeChildCount(links); ++c) {
            area += nodes[c].positionArea.w;
            weighted += nodes[c].positionArea.w * nodes[c].accessibility.x;
        }
        nodes[index].accessibility.x = area > 0.0 ? weighted / area : nodes[nodeFirstChild(links)].accessibility.x;
    }
}
